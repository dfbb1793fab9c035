<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-17T21:54:52.231644+00:00 by Eclipse SUMO netconvert 1.28.0
<netconvertConfiguration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="n.nod.xml"/>
        <edge-files value="n.edg.xml"/>
    </input>

    <output>
        <output-file value="morning.net.xml"/>
    </output>

    <tls_building>
        <tls.default-type value="static"/>
    </tls_building>

    <junctions>
        <no-turnarounds value="true"/>
    </junctions>

</netconvertConfiguration>
-->

<net version="1.20" junctionCornerDetail="5" limitTurnSpeed="5.50" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/net_file.xsd">

    <location netOffset="200.00,200.00" convBoundary="0.00,0.00,400.00,400.00" origBoundary="-200.00,-200.00,200.00,200.00" projParameter="!"/>

    <edge id=":C_0" function="internal">
        <lane id=":C_0_0" index="0" speed="6.51" length="9.03" shape="198.40,207.20 198.05,204.75 197.00,203.00 195.25,201.95 192.80,201.60"/>
    </edge>
    <edge id=":C_1" function="internal">
        <lane id=":C_1_0" index="0" speed="13.89" length="17.60" shape="198.40,207.20 198.40,189.60"/>
    </edge>
    <edge id=":C_2" function="internal">
        <lane id=":C_2_0" index="0" speed="8.00" length="4.07" shape="198.40,207.20 198.95,203.35 199.04,203.20"/>
    </edge>
    <edge id=":C_15" function="internal">
        <lane id=":C_15_0" index="0" speed="8.00" length="10.13" shape="199.04,203.20 200.60,200.60 203.35,198.95 207.20,198.40"/>
    </edge>
    <edge id=":C_3" function="internal">
        <lane id=":C_3_0" index="0" speed="6.51" length="9.03" shape="207.20,201.60 204.75,201.95 203.00,203.00 201.95,204.75 201.60,207.20"/>
    </edge>
    <edge id=":C_4" function="internal">
        <lane id=":C_4_0" index="0" speed="13.89" length="14.40" shape="207.20,201.60 192.80,201.60"/>
    </edge>
    <edge id=":C_5" function="internal">
        <lane id=":C_5_0" index="0" speed="8.67" length="3.71" shape="207.20,201.60 203.56,200.89"/>
    </edge>
    <edge id=":C_16" function="internal">
        <lane id=":C_16_0" index="0" speed="8.67" length="13.14" shape="203.56,200.89 203.35,200.85 200.60,198.60 198.95,194.85 198.40,189.60"/>
    </edge>
    <edge id=":C_6" function="internal">
        <lane id=":C_6_0" index="0" allow="bus" speed="6.51" length="9.03" shape="201.60,189.60 201.95,192.05 203.00,193.80 204.75,194.85 207.20,195.20"/>
        <lane id=":C_6_1" index="1" speed="7.33" length="11.73" shape="201.60,189.60 201.95,193.45 203.00,196.20 204.75,197.85 207.20,198.40"/>
    </edge>
    <edge id=":C_8" function="internal">
        <lane id=":C_8_0" index="0" speed="13.89" length="17.60" shape="201.60,189.60 201.60,207.20"/>
    </edge>
    <edge id=":C_9" function="internal">
        <lane id=":C_9_0" index="0" speed="8.67" length="5.56" shape="201.60,189.60 201.05,194.85 200.94,195.11"/>
    </edge>
    <edge id=":C_17" function="internal">
        <lane id=":C_17_0" index="0" speed="8.67" length="11.29" shape="200.94,195.11 199.40,198.60 196.65,200.85 192.80,201.60"/>
    </edge>
    <edge id=":C_10" function="internal">
        <lane id=":C_10_0" index="0" allow="bus" speed="6.51" length="9.03" shape="192.80,195.20 195.25,194.85 197.00,193.80 198.05,192.05 198.40,189.60"/>
    </edge>
    <edge id=":C_11" function="internal">
        <lane id=":C_11_0" index="0" allow="bus" speed="13.89" length="14.40" shape="192.80,195.20 207.20,195.20"/>
    </edge>
    <edge id=":C_12" function="internal">
        <lane id=":C_12_0" index="0" speed="7.33" length="2.51" shape="192.80,198.40 195.25,197.85"/>
    </edge>
    <edge id=":C_13" function="internal">
        <lane id=":C_13_0" index="0" speed="13.89" length="14.40" shape="192.80,198.40 207.20,198.40"/>
    </edge>
    <edge id=":C_14" function="internal">
        <lane id=":C_14_0" index="0" speed="8.00" length="4.07" shape="192.80,198.40 196.65,198.95 196.80,199.04"/>
    </edge>
    <edge id=":C_18" function="internal">
        <lane id=":C_18_0" index="0" speed="7.33" length="9.21" shape="195.25,197.85 197.00,196.20 198.05,193.45 198.40,189.60"/>
    </edge>
    <edge id=":C_19" function="internal">
        <lane id=":C_19_0" index="0" speed="8.00" length="10.13" shape="196.80,199.04 199.40,200.60 201.05,203.35 201.60,207.20"/>
    </edge>

    <edge id="CE" from="C" to="E" priority="-1">
        <lane id="CE_0" index="0" allow="bus" speed="13.89" length="192.80" shape="207.20,195.20 400.00,195.20"/>
        <lane id="CE_1" index="1" speed="13.89" length="192.80" shape="207.20,198.40 400.00,198.40"/>
    </edge>
    <edge id="CN" from="C" to="N" priority="-1">
        <lane id="CN_0" index="0" speed="13.89" length="192.80" shape="201.60,207.20 201.60,400.00"/>
    </edge>
    <edge id="CS" from="C" to="S" priority="-1">
        <lane id="CS_0" index="0" speed="13.89" length="189.60" shape="198.40,189.60 198.40,0.00"/>
    </edge>
    <edge id="CW" from="C" to="W" priority="-1">
        <lane id="CW_0" index="0" speed="13.89" length="192.80" shape="192.80,201.60 0.00,201.60"/>
    </edge>
    <edge id="EC" from="E" to="C" priority="-1">
        <lane id="EC_0" index="0" speed="13.89" length="192.80" shape="400.00,201.60 207.20,201.60"/>
    </edge>
    <edge id="NC" from="N" to="C" priority="-1">
        <lane id="NC_0" index="0" speed="13.89" length="192.80" shape="198.40,400.00 198.40,207.20"/>
    </edge>
    <edge id="SC" from="S" to="C" priority="-1">
        <lane id="SC_0" index="0" speed="13.89" length="189.60" shape="201.60,0.00 201.60,189.60"/>
    </edge>
    <edge id="WC" from="W" to="C" priority="-1">
        <lane id="WC_0" index="0" allow="bus" speed="13.89" length="192.80" shape="0.00,195.20 192.80,195.20"/>
        <lane id="WC_1" index="1" speed="13.89" length="192.80" shape="0.00,198.40 192.80,198.40"/>
    </edge>

    <tlLogic id="C" type="static" programID="0" offset="0">
        <phase duration="42" state="rrrGGgrrrrGGgGg"/>
        <phase duration="3"  state="rrryyyrrrryyyyy"/>
        <phase duration="42" state="GGgrrrGGGgrrrrr"/>
        <phase duration="3"  state="yyyrrryyyyrrrrr"/>
    </tlLogic>

    <junction id="C" type="traffic_light" x="200.00" y="200.00" incLanes="NC_0 EC_0 SC_0 WC_0 WC_1" intLanes=":C_0_0 :C_1_0 :C_15_0 :C_3_0 :C_4_0 :C_16_0 :C_6_0 :C_6_1 :C_8_0 :C_17_0 :C_10_0 :C_11_0 :C_18_0 :C_13_0 :C_19_0" shape="196.80,207.20 203.20,207.20 203.64,204.98 204.20,204.20 204.98,203.64 205.98,203.31 207.20,203.20 207.20,193.60 204.98,193.16 204.20,192.60 203.64,191.82 203.31,190.82 203.20,189.60 196.80,189.60 196.36,191.82 195.80,192.60 195.02,193.16 194.02,193.49 192.80,193.60 192.80,203.20 195.02,203.64 195.80,204.20 196.36,204.98 196.69,205.98">
        <request index="0"  response="000000000010000" foes="000001000010000" cont="0"/>
        <request index="1"  response="111110000110000" foes="111111000110000" cont="0"/>
        <request index="2"  response="110101111110000" foes="110101111110000" cont="1"/>
        <request index="3"  response="000000000000000" foes="100000100000000" cont="0"/>
        <request index="4"  response="000001000000100" foes="100001100000111" cont="0"/>
        <request index="5"  response="111111000000100" foes="111111100000110" cont="1"/>
        <request index="6"  response="000100000000000" foes="000100000000000" cont="0"/>
        <request index="7"  response="010100000000000" foes="010100000000100" cont="0"/>
        <request index="8"  response="110100000111000" foes="110100000111100" cont="0"/>
        <request index="9"  response="110100000110011" foes="110100000110111" cont="1"/>
        <request index="10" response="000000000000000" foes="001000000100010" cont="0"/>
        <request index="11" response="000001000000000" foes="001001111100010" cont="0"/>
        <request index="12" response="000110000000000" foes="000110000100010" cont="1"/>
        <request index="13" response="000001000000100" foes="000001111100110" cont="0"/>
        <request index="14" response="000001000011100" foes="000001100111110" cont="1"/>
    </junction>
    <junction id="E" type="dead_end" x="400.00" y="200.00" incLanes="CE_0 CE_1" intLanes="" shape="400.00,200.00 400.00,193.60 400.00,200.00"/>
    <junction id="N" type="dead_end" x="200.00" y="400.00" incLanes="CN_0" intLanes="" shape="200.00,400.00 203.20,400.00 200.00,400.00"/>
    <junction id="S" type="dead_end" x="200.00" y="0.00" incLanes="CS_0" intLanes="" shape="200.00,0.00 196.80,0.00 200.00,0.00"/>
    <junction id="W" type="dead_end" x="0.00" y="200.00" incLanes="CW_0" intLanes="" shape="0.00,200.00 0.00,203.20 0.00,200.00"/>

    <junction id=":C_15_0" type="internal" x="199.04" y="203.20" incLanes=":C_2_0 SC_0" intLanes=":C_4_0 :C_5_0 :C_6_0 :C_6_1 :C_8_0 :C_11_0 :C_13_0 :C_14_0"/>
    <junction id=":C_16_0" type="internal" x="203.56" y="200.89" incLanes=":C_5_0 WC_0 WC_1" intLanes=":C_1_0 :C_2_0 :C_8_0 :C_9_0 :C_10_0 :C_11_0 :C_12_0 :C_13_0"/>
    <junction id=":C_17_0" type="internal" x="200.94" y="195.11" incLanes=":C_9_0 NC_0" intLanes=":C_0_0 :C_1_0 :C_4_0 :C_5_0 :C_11_0 :C_13_0 :C_14_0"/>
    <junction id=":C_18_0" type="internal" x="195.25" y="197.85" incLanes=":C_12_0 WC_0" intLanes=":C_1_0 :C_5_0 :C_10_0 :C_11_0"/>
    <junction id=":C_19_0" type="internal" x="196.80" y="199.04" incLanes=":C_14_0 EC_0" intLanes=":C_1_0 :C_2_0 :C_3_0 :C_4_0 :C_8_0 :C_9_0"/>

    <connection from="EC" to="CN" fromLane="0" toLane="0" via=":C_3_0" tl="C" linkIndex="3" dir="r" state="O"/>
    <connection from="EC" to="CW" fromLane="0" toLane="0" via=":C_4_0" tl="C" linkIndex="4" dir="s" state="O"/>
    <connection from="EC" to="CS" fromLane="0" toLane="0" via=":C_5_0" tl="C" linkIndex="5" dir="l" state="o"/>
    <connection from="NC" to="CW" fromLane="0" toLane="0" via=":C_0_0" tl="C" linkIndex="0" dir="r" state="o"/>
    <connection from="NC" to="CS" fromLane="0" toLane="0" via=":C_1_0" tl="C" linkIndex="1" dir="s" state="o"/>
    <connection from="NC" to="CE" fromLane="0" toLane="1" via=":C_2_0" tl="C" linkIndex="2" dir="l" state="o"/>
    <connection from="SC" to="CE" fromLane="0" toLane="0" via=":C_6_0" tl="C" linkIndex="6" dir="r" state="o"/>
    <connection from="SC" to="CE" fromLane="0" toLane="1" via=":C_6_1" tl="C" linkIndex="7" dir="r" state="o"/>
    <connection from="SC" to="CN" fromLane="0" toLane="0" via=":C_8_0" tl="C" linkIndex="8" dir="s" state="o"/>
    <connection from="SC" to="CW" fromLane="0" toLane="0" via=":C_9_0" tl="C" linkIndex="9" dir="l" state="o"/>
    <connection from="WC" to="CS" fromLane="0" toLane="0" via=":C_10_0" tl="C" linkIndex="10" dir="r" state="O"/>
    <connection from="WC" to="CE" fromLane="0" toLane="0" via=":C_11_0" tl="C" linkIndex="11" dir="s" state="O"/>
    <connection from="WC" to="CS" fromLane="1" toLane="0" via=":C_12_0" tl="C" linkIndex="12" dir="r" state="o"/>
    <connection from="WC" to="CE" fromLane="1" toLane="1" via=":C_13_0" tl="C" linkIndex="13" dir="s" state="O"/>
    <connection from="WC" to="CN" fromLane="1" toLane="0" via=":C_14_0" tl="C" linkIndex="14" dir="l" state="o"/>

    <connection from=":C_0" to="CW" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":C_1" to="CS" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":C_2" to="CE" fromLane="0" toLane="1" via=":C_15_0" dir="l" state="m"/>
    <connection from=":C_15" to="CE" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":C_3" to="CN" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":C_4" to="CW" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":C_5" to="CS" fromLane="0" toLane="0" via=":C_16_0" dir="l" state="m"/>
    <connection from=":C_16" to="CS" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":C_6" to="CE" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":C_6" to="CE" fromLane="1" toLane="1" dir="r" state="M"/>
    <connection from=":C_8" to="CN" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":C_9" to="CW" fromLane="0" toLane="0" via=":C_17_0" dir="l" state="m"/>
    <connection from=":C_17" to="CW" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":C_10" to="CS" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":C_11" to="CE" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":C_12" to="CS" fromLane="0" toLane="0" via=":C_18_0" dir="r" state="m"/>
    <connection from=":C_18" to="CS" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":C_13" to="CE" fromLane="0" toLane="1" dir="s" state="M"/>
    <connection from=":C_14" to="CN" fromLane="0" toLane="0" via=":C_19_0" dir="l" state="m"/>
    <connection from=":C_19" to="CN" fromLane="0" toLane="0" dir="l" state="M"/>

</net>
