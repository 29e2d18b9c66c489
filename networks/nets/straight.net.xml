<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-13 20:33:47 by Eclipse SUMO netconvert Version 1.15.0
<configuration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="straight.nod.xml"/>
        <edge-files value="straight.edg.xml"/>
    </input>

    <output>
        <output-file value="../straight.net.xml"/>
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

    <location netOffset="0.00,0.00" convBoundary="0.00,0.00,400.00,0.00" origBoundary="0.00,0.00,400.00,0.00" projParameter="!"/>

    <edge id="east" from="w" to="e" priority="-1">
        <lane id="east_0" index="0" speed="22.22" length="400.00" width="3.50" shape="0.00,-8.75 400.00,-8.75"/>
        <lane id="east_1" index="1" speed="22.22" length="400.00" width="3.50" shape="0.00,-5.25 400.00,-5.25"/>
        <lane id="east_2" index="2" speed="22.22" length="400.00" width="3.50" shape="0.00,-1.75 400.00,-1.75"/>
    </edge>
    <edge id="west" from="e" to="w" priority="-1">
        <lane id="west_0" index="0" speed="22.22" length="400.00" width="3.50" shape="400.00,8.75 0.00,8.75"/>
        <lane id="west_1" index="1" speed="22.22" length="400.00" width="3.50" shape="400.00,5.25 0.00,5.25"/>
        <lane id="west_2" index="2" speed="22.22" length="400.00" width="3.50" shape="400.00,1.75 0.00,1.75"/>
    </edge>

    <junction id="e" type="dead_end" x="400.00" y="0.00" incLanes="east_0 east_1 east_2" intLanes="" shape="400.00,0.00 400.00,-10.50 400.00,0.00"/>
    <junction id="w" type="dead_end" x="0.00" y="0.00" incLanes="west_0 west_1 west_2" intLanes="" shape="0.00,0.00 0.00,10.50 0.00,0.00"/>

</net>
