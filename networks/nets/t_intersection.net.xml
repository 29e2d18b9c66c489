<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-13 20:33:49 by Eclipse SUMO netconvert Version 1.15.0
<configuration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="t_intersection.nod.xml"/>
        <edge-files value="t_intersection.edg.xml"/>
    </input>

    <output>
        <output-file value="../t_intersection.net.xml"/>
        <output.street-names value="false"/>
    </output>

    <processing>
        <offset.disable-normalization value="true"/>
    </processing>

    <building_defaults>
        <default.lanewidth value="3.5"/>
        <default.junctions.radius value="10"/>
    </building_defaults>

    <junctions>
        <no-turnarounds value="true"/>
        <junctions.corner-detail value="8"/>
    </junctions>

    <report>
        <no-warnings value="true"/>
    </report>

</configuration>
-->

<net version="1.9" junctionCornerDetail="8" limitTurnSpeed="5.50" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/net_file.xsd">

    <location netOffset="0.00,0.00" convBoundary="-150.00,-150.00,150.00,0.00" origBoundary="-150.00,-150.00,150.00,0.00" projParameter="!"/>

    <edge id=":c_0" function="internal">
        <lane id=":c_0_0" index="0" speed="13.89" length="34.00" width="3.50" shape="17.00,5.25 -17.00,5.25"/>
        <lane id=":c_0_1" index="1" speed="13.89" length="34.00" width="3.50" shape="17.00,1.75 -17.00,1.75"/>
    </edge>
    <edge id=":c_2" function="internal">
        <lane id=":c_2_0" index="0" speed="11.48" length="6.07" width="3.50" shape="17.00,1.75 10.99,0.89"/>
    </edge>
    <edge id=":c_8" function="internal">
        <lane id=":c_8_0" index="0" speed="11.48" length="24.16" width="3.50" shape="10.99,0.89 8.80,0.58 2.94,-2.94 -0.58,-8.80 -1.75,-17.00"/>
    </edge>
    <edge id=":c_3" function="internal">
        <lane id=":c_3_0" index="0" speed="9.19" length="18.95" width="3.50" shape="5.25,-17.00 5.98,-11.86 8.19,-8.19 11.86,-5.98 17.00,-5.25"/>
    </edge>
    <edge id=":c_4" function="internal">
        <lane id=":c_4_0" index="0" speed="11.48" length="30.24" width="3.50" shape="1.75,-17.00 0.58,-8.80 -2.94,-2.94 -8.80,0.58 -17.00,1.75"/>
    </edge>
    <edge id=":c_5" function="internal">
        <lane id=":c_5_0" index="0" speed="9.19" length="18.95" width="3.50" shape="-17.00,-5.25 -11.86,-5.98 -8.19,-8.19 -5.98,-11.86 -5.25,-17.00"/>
    </edge>
    <edge id=":c_6" function="internal">
        <lane id=":c_6_0" index="0" speed="13.89" length="34.00" width="3.50" shape="-17.00,-5.25 17.00,-5.25"/>
        <lane id=":c_6_1" index="1" speed="13.89" length="34.00" width="3.50" shape="-17.00,-1.75 17.00,-1.75"/>
    </edge>

    <edge id="e_in" from="e" to="c" priority="2">
        <lane id="e_in_0" index="0" speed="13.89" length="133.00" width="3.50" shape="150.00,5.25 17.00,5.25"/>
        <lane id="e_in_1" index="1" speed="13.89" length="133.00" width="3.50" shape="150.00,1.75 17.00,1.75"/>
    </edge>
    <edge id="e_out" from="c" to="e" priority="2">
        <lane id="e_out_0" index="0" speed="13.89" length="133.00" width="3.50" shape="17.00,-5.25 150.00,-5.25"/>
        <lane id="e_out_1" index="1" speed="13.89" length="133.00" width="3.50" shape="17.00,-1.75 150.00,-1.75"/>
    </edge>
    <edge id="s_in" from="s" to="c" priority="1">
        <lane id="s_in_0" index="0" speed="13.89" length="133.00" width="3.50" shape="5.25,-150.00 5.25,-17.00"/>
        <lane id="s_in_1" index="1" speed="13.89" length="133.00" width="3.50" shape="1.75,-150.00 1.75,-17.00"/>
    </edge>
    <edge id="s_out" from="c" to="s" priority="1">
        <lane id="s_out_0" index="0" speed="13.89" length="133.00" width="3.50" shape="-5.25,-17.00 -5.25,-150.00"/>
        <lane id="s_out_1" index="1" speed="13.89" length="133.00" width="3.50" shape="-1.75,-17.00 -1.75,-150.00"/>
    </edge>
    <edge id="w_in" from="w" to="c" priority="2">
        <lane id="w_in_0" index="0" speed="13.89" length="133.00" width="3.50" shape="-150.00,-5.25 -17.00,-5.25"/>
        <lane id="w_in_1" index="1" speed="13.89" length="133.00" width="3.50" shape="-150.00,-1.75 -17.00,-1.75"/>
    </edge>
    <edge id="w_out" from="c" to="w" priority="2">
        <lane id="w_out_0" index="0" speed="13.89" length="133.00" width="3.50" shape="-17.00,5.25 -150.00,5.25"/>
        <lane id="w_out_1" index="1" speed="13.89" length="133.00" width="3.50" shape="-17.00,1.75 -150.00,1.75"/>
    </edge>

    <junction id="c" type="priority" x="0.00" y="0.00" incLanes="e_in_0 e_in_1 s_in_0 s_in_1 w_in_0 w_in_1" intLanes=":c_0_0 :c_0_1 :c_8_0 :c_3_0 :c_4_0 :c_5_0 :c_6_0 :c_6_1" shape="17.00,7.00 17.00,-7.00 14.90,-7.12 13.05,-7.49 11.44,-8.11 10.09,-8.98 8.98,-10.09 8.11,-11.44 7.49,-13.05 7.12,-14.90 7.00,-17.00 -7.00,-17.00 -7.12,-14.90 -7.49,-13.05 -8.11,-11.44 -8.98,-10.09 -10.09,-8.98 -11.44,-8.11 -13.05,-7.49 -14.90,-7.12 -17.00,-7.00 -17.00,7.00" radius="10.00">
        <request index="0" response="00000000" foes="00010000" cont="0"/>
        <request index="1" response="00000000" foes="00010000" cont="0"/>
        <request index="2" response="11000000" foes="11010000" cont="1"/>
        <request index="3" response="11000000" foes="11000000" cont="0"/>
        <request index="4" response="11000111" foes="11000111" cont="0"/>
        <request index="5" response="00000000" foes="00000000" cont="0"/>
        <request index="6" response="00000000" foes="00011100" cont="0"/>
        <request index="7" response="00000000" foes="00011100" cont="0"/>
    </junction>
    <junction id="e" type="dead_end" x="150.00" y="0.00" incLanes="e_out_0 e_out_1" intLanes="" shape="150.00,0.00 150.00,-7.00 150.00,0.00"/>
    <junction id="s" type="dead_end" x="0.00" y="-150.00" incLanes="s_out_0 s_out_1" intLanes="" shape="0.00,-150.00 -7.00,-150.00 0.00,-150.00"/>
    <junction id="w" type="dead_end" x="-150.00" y="0.00" incLanes="w_out_0 w_out_1" intLanes="" shape="-150.00,0.00 -150.00,7.00 -150.00,0.00"/>

    <junction id=":c_8_0" type="internal" x="10.99" y="0.89" incLanes=":c_2_0 w_in_0 w_in_1" intLanes=":c_4_0 :c_6_0 :c_6_1"/>

    <connection from="e_in" to="w_out" fromLane="0" toLane="0" via=":c_0_0" dir="s" state="M"/>
    <connection from="e_in" to="w_out" fromLane="1" toLane="1" via=":c_0_1" dir="s" state="M"/>
    <connection from="e_in" to="s_out" fromLane="1" toLane="1" via=":c_2_0" dir="l" state="m"/>
    <connection from="s_in" to="e_out" fromLane="0" toLane="0" via=":c_3_0" dir="r" state="m"/>
    <connection from="s_in" to="w_out" fromLane="1" toLane="1" via=":c_4_0" dir="l" state="m"/>
    <connection from="w_in" to="s_out" fromLane="0" toLane="0" via=":c_5_0" dir="r" state="M"/>
    <connection from="w_in" to="e_out" fromLane="0" toLane="0" via=":c_6_0" dir="s" state="M"/>
    <connection from="w_in" to="e_out" fromLane="1" toLane="1" via=":c_6_1" dir="s" state="M"/>

    <connection from=":c_0" to="w_out" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":c_0" to="w_out" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":c_2" to="s_out" fromLane="0" toLane="1" via=":c_8_0" dir="l" state="m"/>
    <connection from=":c_8" to="s_out" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":c_3" to="e_out" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":c_4" to="w_out" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":c_5" to="s_out" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":c_6" to="e_out" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":c_6" to="e_out" fromLane="1" toLane="1" dir="s" state="M"/>

</net>
