<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-13 20:33:47 by Eclipse SUMO netconvert Version 1.15.0
<configuration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="single_lane.nod.xml"/>
        <edge-files value="single_lane.edg.xml"/>
    </input>

    <output>
        <output-file value="../single_lane.net.xml"/>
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

    <edge id="ab" from="a" to="b" priority="-1">
        <lane id="ab_0" index="0" speed="22.22" length="400.00" width="3.50" shape="0.00,-1.75 400.00,-1.75"/>
    </edge>

    <junction id="a" type="dead_end" x="0.00" y="0.00" incLanes="" intLanes="" shape="0.00,0.00 0.00,-3.50"/>
    <junction id="b" type="dead_end" x="400.00" y="0.00" incLanes="ab_0" intLanes="" shape="400.00,-3.50 400.00,0.00"/>

</net>
