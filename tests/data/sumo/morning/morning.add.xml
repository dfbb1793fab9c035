<?xml version="1.0" encoding="UTF-8"?>
<!-- What a SUMO user adds beside a network: vehicle types, a traffic-light
     program and a detector that writes its counts to a file. -->
<additional>
    <vType id="commuter" vClass="passenger" tau="2.5" accel="2.2" decel="4.0" minGap="2.0"/>
    <vType id="citybus" vClass="bus" length="12" tau="1.8"/>
    <tlLogic id="C" type="static" programID="morning" offset="0">
        <phase duration="20" state="rrrGGgrrrrGGgGg"/>
        <phase duration="3"  state="rrryyyrrrryyyyy"/>
        <phase duration="20" state="GGgrrrGGGgrrrrr"/>
        <phase duration="3"  state="yyyrrryyyyrrrrr"/>
    </tlLogic>
    <inductionLoop id="loop_CE" lane="CE_1" pos="50" period="60" file="loop.out.xml"/>
</additional>
