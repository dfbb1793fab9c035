<?xml version="1.0" encoding="UTF-8"?>
<!-- Morning demand from 7:00 (25200 s): cars of the additional file's
     `commuter` type and buses on the WC/CE bus lane, sorted by departure as
     SUMO requires. -->
<routes>
    <flow id="east" type="commuter" begin="25200.5" end="26400" period="6" from="WC" to="CE" departLane="1"/>
    <flow id="bus" type="citybus" begin="25201" end="26400" period="20" from="WC" to="CE" departLane="0"/>
    <flow id="west" type="commuter" begin="25202" end="26400" period="7" from="EC" to="CW"/>
    <flow id="north" type="commuter" begin="25203" end="26400" period="9" from="SC" to="CN"/>
    <flow id="turn" type="commuter" begin="25205" end="26400" period="11" from="NC" to="CE" departLane="best"/>
</routes>
