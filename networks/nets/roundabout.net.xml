<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-13 20:10:17 by Eclipse SUMO netconvert Version 1.15.0
<configuration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="roundabout.nod.xml"/>
        <edge-files value="roundabout.edg.xml"/>
    </input>

    <output>
        <output-file value="../roundabout.net.xml"/>
        <output.street-names value="false"/>
    </output>

    <processing>
        <offset.disable-normalization value="true"/>
    </processing>

    <building_defaults>
        <default.lanewidth value="3.5"/>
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

    <location netOffset="0.00,0.00" convBoundary="-175.00,-175.00,175.00,175.00" origBoundary="-175.00,-175.00,175.00,175.00" projParameter="!"/>

    <edge id=":re_0" function="internal">
        <lane id=":re_0_0" index="0" speed="7.26" length="8.85" width="3.50" shape="34.82,5.25 32.57,5.56 30.74,6.51 29.34,8.08 28.36,10.29"/>
        <lane id=":re_0_1" index="1" speed="8.97" length="13.95" width="3.50" shape="34.82,1.75 31.37,2.26 28.56,3.79 26.37,6.35 24.82,9.93"/>
    </edge>
    <edge id=":re_2" function="internal">
        <lane id=":re_2_0" index="0" speed="7.26" length="8.85" width="3.50" shape="28.36,-10.29 29.34,-8.08 30.74,-6.51 32.57,-5.56 34.82,-5.25"/>
        <lane id=":re_2_1" index="1" speed="8.13" length="11.31" width="3.50" shape="28.36,-10.29 29.74,-6.55 31.27,-3.88 32.97,-2.28 34.82,-1.75"/>
    </edge>
    <edge id=":re_4" function="internal">
        <lane id=":re_4_0" index="0" speed="13.89" length="20.73" width="3.50" shape="28.36,-10.29 30.00,-4.38 30.54,-0.00 30.00,4.38 28.36,10.29"/>
        <lane id=":re_4_1" index="1" speed="13.89" length="20.73" width="3.50" shape="24.82,-9.93 26.44,-4.15 26.98,0.00 26.44,4.15 24.82,9.93"/>
    </edge>
    <edge id=":rn_0" function="internal">
        <lane id=":rn_0_0" index="0" speed="7.26" length="8.85" width="3.50" shape="-5.25,34.82 -5.56,32.57 -6.51,30.74 -8.08,29.34 -10.29,28.36"/>
        <lane id=":rn_0_1" index="1" speed="8.97" length="13.95" width="3.50" shape="-1.75,34.82 -2.26,31.37 -3.79,28.56 -6.35,26.37 -9.93,24.82"/>
    </edge>
    <edge id=":rn_2" function="internal">
        <lane id=":rn_2_0" index="0" speed="7.26" length="8.85" width="3.50" shape="10.29,28.36 8.08,29.34 6.51,30.74 5.56,32.57 5.25,34.82"/>
        <lane id=":rn_2_1" index="1" speed="8.13" length="11.31" width="3.50" shape="10.29,28.36 6.55,29.74 3.88,31.27 2.28,32.97 1.75,34.82"/>
    </edge>
    <edge id=":rn_4" function="internal">
        <lane id=":rn_4_0" index="0" speed="13.89" length="20.73" width="3.50" shape="10.29,28.36 4.38,30.00 0.00,30.54 -4.38,30.00 -10.29,28.36"/>
        <lane id=":rn_4_1" index="1" speed="13.89" length="20.73" width="3.50" shape="9.93,24.82 4.15,26.44 -0.00,26.98 -4.15,26.44 -9.93,24.82"/>
    </edge>
    <edge id=":rs_0" function="internal">
        <lane id=":rs_0_0" index="0" speed="7.26" length="8.85" width="3.50" shape="5.25,-34.82 5.56,-32.57 6.51,-30.74 8.08,-29.34 10.29,-28.36"/>
        <lane id=":rs_0_1" index="1" speed="8.97" length="13.95" width="3.50" shape="1.75,-34.82 2.26,-31.37 3.79,-28.56 6.35,-26.37 9.93,-24.82"/>
    </edge>
    <edge id=":rs_2" function="internal">
        <lane id=":rs_2_0" index="0" speed="7.26" length="8.85" width="3.50" shape="-10.29,-28.36 -8.08,-29.34 -6.51,-30.74 -5.56,-32.57 -5.25,-34.82"/>
        <lane id=":rs_2_1" index="1" speed="8.13" length="11.31" width="3.50" shape="-10.29,-28.36 -6.55,-29.74 -3.88,-31.27 -2.28,-32.97 -1.75,-34.82"/>
    </edge>
    <edge id=":rs_4" function="internal">
        <lane id=":rs_4_0" index="0" speed="13.89" length="20.73" width="3.50" shape="-10.29,-28.36 -4.38,-30.00 -0.00,-30.54 4.38,-30.00 10.29,-28.36"/>
        <lane id=":rs_4_1" index="1" speed="13.89" length="20.73" width="3.50" shape="-9.93,-24.82 -4.15,-26.44 0.00,-26.98 4.15,-26.44 9.93,-24.82"/>
    </edge>
    <edge id=":rw_0" function="internal">
        <lane id=":rw_0_0" index="0" speed="7.26" length="8.85" width="3.50" shape="-28.36,10.29 -29.34,8.08 -30.74,6.51 -32.57,5.56 -34.82,5.25"/>
        <lane id=":rw_0_1" index="1" speed="8.13" length="11.31" width="3.50" shape="-28.36,10.29 -29.74,6.55 -31.27,3.88 -32.97,2.28 -34.82,1.75"/>
    </edge>
    <edge id=":rw_2" function="internal">
        <lane id=":rw_2_0" index="0" speed="13.89" length="20.73" width="3.50" shape="-28.36,10.29 -30.00,4.38 -30.54,0.00 -30.00,-4.38 -28.36,-10.29"/>
        <lane id=":rw_2_1" index="1" speed="13.89" length="20.73" width="3.50" shape="-24.82,9.93 -26.44,4.15 -26.98,-0.00 -26.44,-4.15 -24.82,-9.93"/>
    </edge>
    <edge id=":rw_4" function="internal">
        <lane id=":rw_4_0" index="0" speed="7.26" length="8.85" width="3.50" shape="-34.82,-5.25 -32.57,-5.56 -30.74,-6.51 -29.34,-8.08 -28.36,-10.29"/>
        <lane id=":rw_4_1" index="1" speed="8.97" length="13.95" width="3.50" shape="-34.82,-1.75 -31.37,-2.26 -28.56,-3.79 -26.37,-6.35 -24.82,-9.93"/>
    </edge>

    <edge id="in_e" from="oe" to="re" priority="-1">
        <lane id="in_e_0" index="0" speed="13.89" length="140.18" width="3.50" shape="175.00,5.25 34.82,5.25"/>
        <lane id="in_e_1" index="1" speed="13.89" length="140.18" width="3.50" shape="175.00,1.75 34.82,1.75"/>
    </edge>
    <edge id="in_n" from="on" to="rn" priority="-1">
        <lane id="in_n_0" index="0" speed="13.89" length="140.18" width="3.50" shape="-5.25,175.00 -5.25,34.82"/>
        <lane id="in_n_1" index="1" speed="13.89" length="140.18" width="3.50" shape="-1.75,175.00 -1.75,34.82"/>
    </edge>
    <edge id="in_s" from="os" to="rs" priority="-1">
        <lane id="in_s_0" index="0" speed="13.89" length="140.18" width="3.50" shape="5.25,-175.00 5.25,-34.82"/>
        <lane id="in_s_1" index="1" speed="13.89" length="140.18" width="3.50" shape="1.75,-175.00 1.75,-34.82"/>
    </edge>
    <edge id="in_w" from="ow" to="rw" priority="-1">
        <lane id="in_w_0" index="0" speed="13.89" length="140.18" width="3.50" shape="-175.00,-5.25 -34.82,-5.25"/>
        <lane id="in_w_1" index="1" speed="13.89" length="140.18" width="3.50" shape="-175.00,-1.75 -34.82,-1.75"/>
    </edge>
    <edge id="out_e" from="re" to="oe" priority="-1">
        <lane id="out_e_0" index="0" speed="13.89" length="140.18" width="3.50" shape="34.82,-5.25 175.00,-5.25"/>
        <lane id="out_e_1" index="1" speed="13.89" length="140.18" width="3.50" shape="34.82,-1.75 175.00,-1.75"/>
    </edge>
    <edge id="out_n" from="rn" to="on" priority="-1">
        <lane id="out_n_0" index="0" speed="13.89" length="140.18" width="3.50" shape="5.25,34.82 5.25,175.00"/>
        <lane id="out_n_1" index="1" speed="13.89" length="140.18" width="3.50" shape="1.75,34.82 1.75,175.00"/>
    </edge>
    <edge id="out_s" from="rs" to="os" priority="-1">
        <lane id="out_s_0" index="0" speed="13.89" length="140.18" width="3.50" shape="-5.25,-34.82 -5.25,-175.00"/>
        <lane id="out_s_1" index="1" speed="13.89" length="140.18" width="3.50" shape="-1.75,-34.82 -1.75,-175.00"/>
    </edge>
    <edge id="out_w" from="rw" to="ow" priority="-1">
        <lane id="out_w_0" index="0" speed="13.89" length="140.18" width="3.50" shape="-34.82,5.25 -175.00,5.25"/>
        <lane id="out_w_1" index="1" speed="13.89" length="140.18" width="3.50" shape="-34.82,1.75 -175.00,1.75"/>
    </edge>
    <edge id="ring_en" from="re" to="rn" priority="-1" shape="25.00,0.00 24.52,4.88 23.10,9.57 20.79,13.89 17.68,17.68 13.89,20.79 9.57,23.10 4.88,24.52 0.00,25.00">
        <lane id="ring_en_0" index="0" speed="13.89" length="24.04" width="3.50" shape="28.36,10.29 27.97,11.59 25.17,16.82 21.41,21.41 16.82,25.17 11.59,27.97 10.29,28.36"/>
        <lane id="ring_en_1" index="1" speed="13.89" length="24.04" width="3.50" shape="24.82,9.93 24.72,10.24 22.25,14.87 18.92,18.92 14.87,22.25 10.24,24.72 9.93,24.82"/>
    </edge>
    <edge id="ring_nw" from="rn" to="rw" priority="-1" shape="0.00,25.00 -4.88,24.52 -9.57,23.10 -13.89,20.79 -17.68,17.68 -20.79,13.89 -23.10,9.57 -24.52,4.88 -25.00,0.00">
        <lane id="ring_nw_0" index="0" speed="13.89" length="24.04" width="3.50" shape="-10.29,28.36 -11.59,27.97 -16.82,25.17 -21.41,21.41 -25.17,16.82 -27.97,11.59 -28.36,10.29"/>
        <lane id="ring_nw_1" index="1" speed="13.89" length="24.04" width="3.50" shape="-9.93,24.82 -10.24,24.72 -14.87,22.25 -18.92,18.92 -22.25,14.87 -24.72,10.24 -24.82,9.93"/>
    </edge>
    <edge id="ring_se" from="rs" to="re" priority="-1" shape="0.00,-25.00 4.88,-24.52 9.57,-23.10 13.89,-20.79 17.68,-17.68 20.79,-13.89 23.10,-9.57 24.52,-4.88 25.00,0.00">
        <lane id="ring_se_0" index="0" speed="13.89" length="24.04" width="3.50" shape="10.29,-28.36 11.59,-27.97 16.82,-25.17 21.41,-21.41 25.17,-16.82 27.97,-11.59 28.36,-10.29"/>
        <lane id="ring_se_1" index="1" speed="13.89" length="24.04" width="3.50" shape="9.93,-24.82 10.24,-24.72 14.87,-22.25 18.92,-18.92 22.25,-14.87 24.72,-10.24 24.82,-9.93"/>
    </edge>
    <edge id="ring_ws" from="rw" to="rs" priority="-1" shape="-25.00,0.00 -24.52,-4.88 -23.10,-9.57 -20.79,-13.89 -17.68,-17.68 -13.89,-20.79 -9.57,-23.10 -4.88,-24.52 0.00,-25.00">
        <lane id="ring_ws_0" index="0" speed="13.89" length="24.04" width="3.50" shape="-28.36,-10.29 -27.97,-11.59 -25.17,-16.82 -21.41,-21.41 -16.82,-25.17 -11.59,-27.97 -10.29,-28.36"/>
        <lane id="ring_ws_1" index="1" speed="13.89" length="24.04" width="3.50" shape="-24.82,-9.93 -24.72,-10.24 -22.25,-14.87 -18.92,-18.92 -14.87,-22.25 -10.24,-24.72 -9.93,-24.82"/>
    </edge>

    <junction id="oe" type="dead_end" x="175.00" y="0.00" incLanes="out_e_0 out_e_1" intLanes="" shape="175.00,0.00 175.00,-7.00 175.00,0.00"/>
    <junction id="on" type="dead_end" x="0.00" y="175.00" incLanes="out_n_0 out_n_1" intLanes="" shape="0.00,175.00 7.00,175.00 0.00,175.00"/>
    <junction id="os" type="dead_end" x="0.00" y="-175.00" incLanes="out_s_0 out_s_1" intLanes="" shape="0.00,-175.00 -7.00,-175.00 0.00,-175.00"/>
    <junction id="ow" type="dead_end" x="-175.00" y="0.00" incLanes="out_w_0 out_w_1" intLanes="" shape="-175.00,0.00 -175.00,7.00 -175.00,0.00"/>
    <junction id="re" type="priority" x="25.00" y="0.00" incLanes="in_e_0 in_e_1 ring_se_0 ring_se_1" intLanes=":re_0_0 :re_0_1 :re_2_0 :re_2_1 :re_4_0 :re_4_1" shape="34.82,7.00 34.82,-7.00 33.33,-7.17 32.69,-7.39 32.10,-7.69 31.58,-8.07 31.13,-8.54 30.73,-9.10 30.40,-9.74 30.14,-10.47 23.00,-9.74 24.03,-7.58 24.80,-5.41 25.32,-3.25 25.57,-1.08 25.57,1.08 25.32,3.25 24.80,5.41 24.03,7.58 23.00,9.74 30.14,10.47 30.73,9.10 31.13,8.54 31.58,8.07 32.10,7.69 32.69,7.39 33.33,7.17 34.04,7.04">
        <request index="0" response="010000" foes="010000" cont="0"/>
        <request index="1" response="110000" foes="110000" cont="0"/>
        <request index="2" response="000000" foes="000000" cont="0"/>
        <request index="3" response="000000" foes="000000" cont="0"/>
        <request index="4" response="000000" foes="000011" cont="0"/>
        <request index="5" response="000000" foes="000010" cont="0"/>
    </junction>
    <junction id="rn" type="priority" x="0.00" y="25.00" incLanes="in_n_0 in_n_1 ring_en_0 ring_en_1" intLanes=":rn_0_0 :rn_0_1 :rn_2_0 :rn_2_1 :rn_4_0 :rn_4_1" shape="-7.00,34.82 7.00,34.82 7.17,33.33 7.39,32.69 7.69,32.10 8.07,31.58 8.54,31.13 9.10,30.73 9.74,30.40 10.47,30.14 9.74,23.00 7.58,24.03 5.41,24.80 3.25,25.32 1.08,25.57 -1.08,25.57 -3.25,25.32 -5.41,24.80 -7.58,24.03 -9.74,23.00 -10.47,30.14 -9.10,30.73 -8.54,31.13 -8.07,31.58 -7.69,32.10 -7.39,32.69 -7.17,33.33 -7.04,34.04">
        <request index="0" response="010000" foes="010000" cont="0"/>
        <request index="1" response="110000" foes="110000" cont="0"/>
        <request index="2" response="000000" foes="000000" cont="0"/>
        <request index="3" response="000000" foes="000000" cont="0"/>
        <request index="4" response="000000" foes="000011" cont="0"/>
        <request index="5" response="000000" foes="000010" cont="0"/>
    </junction>
    <junction id="rs" type="priority" x="0.00" y="-25.00" incLanes="in_s_0 in_s_1 ring_ws_0 ring_ws_1" intLanes=":rs_0_0 :rs_0_1 :rs_2_0 :rs_2_1 :rs_4_0 :rs_4_1" shape="9.74,-23.00 10.47,-30.14 9.10,-30.73 8.54,-31.13 8.07,-31.58 7.69,-32.10 7.39,-32.69 7.17,-33.33 7.04,-34.04 7.00,-34.82 -7.00,-34.82 -7.17,-33.33 -7.39,-32.69 -7.69,-32.10 -8.07,-31.58 -8.54,-31.13 -9.10,-30.73 -9.74,-30.40 -10.47,-30.14 -9.74,-23.00 -7.58,-24.03 -5.41,-24.80 -3.25,-25.32 -1.08,-25.57 1.08,-25.57 3.25,-25.32 5.41,-24.80 7.58,-24.03">
        <request index="0" response="010000" foes="010000" cont="0"/>
        <request index="1" response="110000" foes="110000" cont="0"/>
        <request index="2" response="000000" foes="000000" cont="0"/>
        <request index="3" response="000000" foes="000000" cont="0"/>
        <request index="4" response="000000" foes="000011" cont="0"/>
        <request index="5" response="000000" foes="000010" cont="0"/>
    </junction>
    <junction id="rw" type="priority" x="-25.00" y="0.00" incLanes="ring_nw_0 ring_nw_1 in_w_0 in_w_1" intLanes=":rw_0_0 :rw_0_1 :rw_2_0 :rw_2_1 :rw_4_0 :rw_4_1" shape="-30.14,10.47 -23.00,9.74 -24.03,7.58 -24.80,5.41 -25.32,3.25 -25.57,1.08 -25.57,-1.08 -25.32,-3.25 -24.80,-5.41 -24.03,-7.58 -23.00,-9.74 -30.14,-10.47 -30.73,-9.10 -31.13,-8.54 -31.58,-8.07 -32.10,-7.69 -32.69,-7.39 -33.33,-7.17 -34.04,-7.04 -34.82,-7.00 -34.82,7.00 -33.33,7.17 -32.69,7.39 -32.10,7.69 -31.58,8.07 -31.13,8.54 -30.73,9.10 -30.40,9.74">
        <request index="0" response="000000" foes="000000" cont="0"/>
        <request index="1" response="000000" foes="000000" cont="0"/>
        <request index="2" response="000000" foes="110000" cont="0"/>
        <request index="3" response="000000" foes="100000" cont="0"/>
        <request index="4" response="000100" foes="000100" cont="0"/>
        <request index="5" response="001100" foes="001100" cont="0"/>
    </junction>

    <connection from="in_e" to="ring_en" fromLane="0" toLane="0" via=":re_0_0" dir="r" state="m" visibility="9.00"/>
    <connection from="in_e" to="ring_en" fromLane="1" toLane="1" via=":re_0_1" dir="r" state="m" visibility="9.00"/>
    <connection from="in_n" to="ring_nw" fromLane="0" toLane="0" via=":rn_0_0" dir="r" state="m" visibility="9.00"/>
    <connection from="in_n" to="ring_nw" fromLane="1" toLane="1" via=":rn_0_1" dir="r" state="m" visibility="9.00"/>
    <connection from="in_s" to="ring_se" fromLane="0" toLane="0" via=":rs_0_0" dir="r" state="m" visibility="9.00"/>
    <connection from="in_s" to="ring_se" fromLane="1" toLane="1" via=":rs_0_1" dir="r" state="m" visibility="9.00"/>
    <connection from="in_w" to="ring_ws" fromLane="0" toLane="0" via=":rw_4_0" dir="r" state="m" visibility="9.00"/>
    <connection from="in_w" to="ring_ws" fromLane="1" toLane="1" via=":rw_4_1" dir="r" state="m" visibility="9.00"/>
    <connection from="ring_en" to="out_n" fromLane="0" toLane="0" via=":rn_2_0" dir="r" state="M"/>
    <connection from="ring_en" to="out_n" fromLane="0" toLane="1" via=":rn_2_1" dir="r" state="M"/>
    <connection from="ring_en" to="ring_nw" fromLane="0" toLane="0" via=":rn_4_0" dir="s" state="M"/>
    <connection from="ring_en" to="ring_nw" fromLane="1" toLane="1" via=":rn_4_1" dir="s" state="M"/>
    <connection from="ring_nw" to="out_w" fromLane="0" toLane="0" via=":rw_0_0" dir="r" state="M"/>
    <connection from="ring_nw" to="out_w" fromLane="0" toLane="1" via=":rw_0_1" dir="r" state="M"/>
    <connection from="ring_nw" to="ring_ws" fromLane="0" toLane="0" via=":rw_2_0" dir="s" state="M"/>
    <connection from="ring_nw" to="ring_ws" fromLane="1" toLane="1" via=":rw_2_1" dir="s" state="M"/>
    <connection from="ring_se" to="out_e" fromLane="0" toLane="0" via=":re_2_0" dir="r" state="M"/>
    <connection from="ring_se" to="out_e" fromLane="0" toLane="1" via=":re_2_1" dir="r" state="M"/>
    <connection from="ring_se" to="ring_en" fromLane="0" toLane="0" via=":re_4_0" dir="s" state="M"/>
    <connection from="ring_se" to="ring_en" fromLane="1" toLane="1" via=":re_4_1" dir="s" state="M"/>
    <connection from="ring_ws" to="out_s" fromLane="0" toLane="0" via=":rs_2_0" dir="r" state="M"/>
    <connection from="ring_ws" to="out_s" fromLane="0" toLane="1" via=":rs_2_1" dir="r" state="M"/>
    <connection from="ring_ws" to="ring_se" fromLane="0" toLane="0" via=":rs_4_0" dir="s" state="M"/>
    <connection from="ring_ws" to="ring_se" fromLane="1" toLane="1" via=":rs_4_1" dir="s" state="M"/>

    <connection from=":re_0" to="ring_en" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":re_0" to="ring_en" fromLane="1" toLane="1" dir="r" state="M"/>
    <connection from=":re_2" to="out_e" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":re_2" to="out_e" fromLane="1" toLane="1" dir="r" state="M"/>
    <connection from=":re_4" to="ring_en" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":re_4" to="ring_en" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":rn_0" to="ring_nw" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":rn_0" to="ring_nw" fromLane="1" toLane="1" dir="r" state="M"/>
    <connection from=":rn_2" to="out_n" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":rn_2" to="out_n" fromLane="1" toLane="1" dir="r" state="M"/>
    <connection from=":rn_4" to="ring_nw" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":rn_4" to="ring_nw" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":rs_0" to="ring_se" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":rs_0" to="ring_se" fromLane="1" toLane="1" dir="r" state="M"/>
    <connection from=":rs_2" to="out_s" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":rs_2" to="out_s" fromLane="1" toLane="1" dir="r" state="M"/>
    <connection from=":rs_4" to="ring_se" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":rs_4" to="ring_se" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":rw_0" to="out_w" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":rw_0" to="out_w" fromLane="1" toLane="1" dir="r" state="M"/>
    <connection from=":rw_2" to="ring_ws" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":rw_2" to="ring_ws" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":rw_4" to="ring_ws" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":rw_4" to="ring_ws" fromLane="1" toLane="1" dir="r" state="M"/>

    <roundabout nodes="re rn rs rw" edges="ring_en ring_nw ring_se ring_ws"/>

</net>
