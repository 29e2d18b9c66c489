<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-13 20:33:48 by Eclipse SUMO netconvert Version 1.15.0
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

    <location netOffset="0.00,0.00" convBoundary="-175.00,-175.00,175.00,175.00" origBoundary="-175.00,-175.00,175.00,175.00" projParameter="!"/>

    <edge id=":re_0" function="internal">
        <lane id=":re_0_0" index="0" speed="11.29" length="18.23" width="3.50" shape="40.26,5.25 36.03,5.87 32.26,7.73 28.93,10.83 26.05,15.17"/>
        <lane id=":re_0_1" index="1" speed="12.70" length="23.26" width="3.50" shape="40.26,1.75 35.01,2.56 30.28,4.99 26.05,9.04 22.33,14.71"/>
    </edge>
    <edge id=":re_2" function="internal">
        <lane id=":re_2_0" index="0" speed="11.29" length="18.23" width="3.50" shape="26.05,-15.17 28.93,-10.83 32.26,-7.73 36.03,-5.87 40.26,-5.25"/>
        <lane id=":re_2_1" index="1" speed="11.90" length="20.34" width="3.50" shape="26.05,-15.17 29.63,-9.30 33.19,-5.11 36.73,-2.59 40.26,-1.75"/>
    </edge>
    <edge id=":re_4" function="internal">
        <lane id=":re_4_0" index="0" speed="13.89" length="31.17" width="3.50" shape="26.05,-15.17 29.09,-7.59 30.11,0.00 29.09,7.59 26.05,15.17"/>
        <lane id=":re_4_1" index="1" speed="13.89" length="31.17" width="3.50" shape="22.33,-14.71 25.28,-7.35 26.26,0.00 25.28,7.35 22.33,14.71"/>
    </edge>
    <edge id=":rn_0" function="internal">
        <lane id=":rn_0_0" index="0" speed="11.29" length="18.23" width="3.50" shape="-5.25,40.26 -5.87,36.03 -7.73,32.26 -10.83,28.93 -15.17,26.05"/>
        <lane id=":rn_0_1" index="1" speed="12.70" length="23.26" width="3.50" shape="-1.75,40.26 -2.56,35.01 -4.99,30.28 -9.04,26.05 -14.71,22.33"/>
    </edge>
    <edge id=":rn_2" function="internal">
        <lane id=":rn_2_0" index="0" speed="11.29" length="18.23" width="3.50" shape="15.17,26.05 10.83,28.93 7.73,32.26 5.87,36.03 5.25,40.26"/>
        <lane id=":rn_2_1" index="1" speed="11.90" length="20.34" width="3.50" shape="15.17,26.05 9.30,29.63 5.11,33.19 2.59,36.73 1.75,40.26"/>
    </edge>
    <edge id=":rn_4" function="internal">
        <lane id=":rn_4_0" index="0" speed="13.89" length="31.17" width="3.50" shape="15.17,26.05 7.59,29.09 -0.00,30.11 -7.59,29.09 -15.17,26.05"/>
        <lane id=":rn_4_1" index="1" speed="13.89" length="31.17" width="3.50" shape="14.71,22.33 7.35,25.28 -0.00,26.26 -7.35,25.28 -14.71,22.33"/>
    </edge>
    <edge id=":rs_0" function="internal">
        <lane id=":rs_0_0" index="0" speed="11.29" length="18.23" width="3.50" shape="5.25,-40.26 5.87,-36.03 7.73,-32.26 10.83,-28.93 15.17,-26.05"/>
        <lane id=":rs_0_1" index="1" speed="12.70" length="23.26" width="3.50" shape="1.75,-40.26 2.56,-35.01 4.99,-30.28 9.04,-26.05 14.71,-22.33"/>
    </edge>
    <edge id=":rs_2" function="internal">
        <lane id=":rs_2_0" index="0" speed="11.29" length="18.23" width="3.50" shape="-15.17,-26.25,40.26 -5.87,36.03 -7.73,32.26 -10.83,28.93 -15.17,26.05"/>
        <lane id=":rn_0_1" index="1" speed="12.70" length="23.26" width="3.50" shape="-1.75,40.26 -2.56,35.01 -4.99,30.28 -9.04,26.05 -14.71,22.33"/>
    </edge>
    <edge id=":rn_2" function="internal">
        <lane id=":rn_2_0" index="0" speed="11.29" length="18.23" width="3.50" shape="15.17,26.05 10.83,28.93 7.73,32.26 5.87,36.03 5.25,40.26"/>
        <lane id=":rn_2_1" index="1" speed="11.90" length="20.34" width="3.50" shape="15.17,26.05 9.30,29.63 5.11,33.19 2.59,36.73 1.75,40.26"/>
    </edge>
    <edge id=":rn_4" function="internal">
        <lane id=":rn_4_0" index="0" speed="13.89" length="31.17" width="3.50" shape="15.17,26.05 7.59,29.09 -0.00,30.11 -7.59,29.09 -15.17,26.05"/>
        <lane id=":rn_4_1" index="1" speed="13.89" length="31.17" width="3.50" shape="14.71,22.33 7.35,25.28 -0.00,26.26 -7.35,25.28 -14.71,22.33"/>
    </edge>
    <edge id=":rs_0" function="internal">
        <lane id=":rs_0_0" index="0" speed="11.29" length="18.23" width="3.50" shape="5.25,-40.26 5.87,-36.03 7.73,-32.26 10.83,-28.93 15.17,-26.05"/>
        <lane id=":rs_0_1" index="1" speed="12.70" length="23.26" width="3.50" shape="1.75,-40.26 2.56,-35.01 4.99,-30.28 9.04,-26.05 14.71,-22.33"/>
    </edge>
    <edge id=":rs_2" function="internal">
        <lane id=":rs_2_0" index="0" speed="11.29" length="18.23" width="3.50" shape="-15.17,-26.05 -10.83,-28.93 -7.73,-32.26 -5.87,-36.03 -5.25,-40.26"/>
        <lane id=":rs_2_1" index="1" speed="11.90" length="20.34" width="3.50" shape="-15.17,-26.05 -9.30,-29.63 -5.11,-33.19 -2.59,-36.73 -1.75,-40.26"/>
    </edge>
    <edge id=":rs_4" function="internal">
        <lane id=":rs_4_0" index="0" speed="13.89" length="31.17" width="3.50" shape="-15.17,-26.05 -7.59,-29.09 0.00,-30.11 7.59,-29.09 15.17,-26.05"/>
        <lane id=":rs_4_1" index="1" speed="13.89" length="31.17" width="3.50" shape="-14.71,-22.33 -7.35,-25.28 0.00,-26.26 7.35,-25.28 14.71,-22.33"/>
    </edge>
    <edge id=":rw_0" function="internal">
        <lane id=":rw_0_0" index="0" speed="11.29" langth="18.23" width="3.50" shape="-26.05,15.17 -28.93,10.83 -32.26,7.73 -36.03,5.87 -40.26,5.25"/>
        <lane id=":rw_0_1" index="1" speed="11.90" length="20.34" width="3.50" shape="-26.05,15.17 -29.63,9.30 -33.19,5.11 -36.73,2.59 -40.26,1.75"/>
    </edge>
    <edge id=":rw_2" function="internal">
        <lane id=":rw_2_0" index="0" speed="13.89" length="31.17" width="3.50" shape="-26.05,15.17 -29.09,7.59 -30.11,-0.00 -29.09,-7.59 -26.05,-15.17"/>
        <lane id=":rw_2_1" index="1" speed="13.89" length="31.17" width="3.50" shape="-22.33,14.71 -25.28,7.35 -26.26,-0.00 -25.28,-7.35 -2:.33,-14.71"/>
    </edge>
    <edge id=":rw_4" function="internal">
        <lane id=":rw_4_0" index="0" speed="11.29" length="18.23" width="3.50" shape="-40.26,-5.25 -36.03,-5.87 -32.26,-7.73 -28.93,-10.83 -26.05,-15.17"/>
        <lane id=":rw_4_1" index="1" speed="12.70" length="23.26" width="3.50" shape="-40.26,-1.ÉÊßÒÌÊÑÈ1,-2.56 -30.28,-4.99 -26.05,-9.04 -22.33,-14.71"/>
    </edge>

    <edge id="in_e" from="oe" to="re" priority="-1">
        <lane id="in_e_0" index="0" speed="13.89" length="134.74" width="3.50" shape="175.00,5.25 40.26,5.25"/>
        <lane id="in_e_1" index="1" speed="13.89" length="134.74" width="3.50" shape="175.00,1.75 40.26,1.75"/>
    </edge>
    <edge id="in_n" from="on" to="rn" priority="-1">
        <lane id="in_n_0" index="0" speed="13.89" length="134.74" width="3.50" shape="-5.25,175.00 -5.25,40.26"/>
        <lane id="in_n_1" index="1" speed="13.89" length="134.74" width="3.50" shape="-1.75,175.00 -1.75,40.26"/>
    </edge>
    <edge id="in_s" from="os" to="rs" priority="-1">
        <lane id="in_s_0" index="0" speed="13.89" length="134.74" width="3.50" shape="5.25,-175.00 5.25,-40.26"/>
        <lane id="in_s_1" index="1" speed="13.89" length="134.74" width="3.50" shape="1.75,-175.00 1.75,-40.26"/>
    </edge>
    <edge id="in_w" from="ow" to="rw" priority="-1">
        <lane id="in_w_0" index="0" speed="13.89" length="134.74" width="3.50" shape="-175.00,-5.25 -40.26,-5.25"/>
        <lane id="in_w_1" index="1" speed="13.89" length="134.74" width="3.50" shape="-175.00,-1.75 -40.26,-1.75"/>
    </edge>
    <edge id="out_e" from="re" to="oe" priority="-1">
        <lane id="out_e_0" index="0" speed="13.89" length="134.74" width="3.50" shape="40.26,-5.25 175.00,-5.205 -10.83,-28.93 -7.73,-32.26 -5.87,-36.03 -5.25,-40.26"/>
        <lane id=":rs_2_1" index="1" speed="11.90" length="20.34" width="3.50" shape="-15.17,-26.05 -9.30,-29.63 -5.11,-33.19 -2.59,-36.73 -1.75,-40.26"/>
    </edge>
    <edge id=":rs_4" function="internal">
        <lane id=":rs_4_0" index="0" speed="13.89" length="31.17" width="3.50" shape="-15.17,-26.05 -7.59,-29.09 0.00,-30.11 7.59,-29.09 15.17,-26.05"/>
        <lane id=":rs_4_1" index="1" speed="13.89" length="31.17" width="3.50" shape="-14.71,-22.33 -7.35,-25.28 0.00,-26.26 7.35,-25.28 14.71,-22.33"/>
    </edge>
    <edge id=":rw_0" function="internal">
        <lane id=":rw_0_0" index="0" speed="11.29" langth="18.23" width="3.50" shape="-26.05,15.17 -28.93,10.83 -32.26,7.73 -36.03,5.87 -40.26,5.25"/>
        <lane id=":rw_0_1" index="1" speed="11.90" length="20.34" width="3.50" shape="-26.05,15.17 -29.63,9.30 -33.19,5.11 -36.73,2.59 -40.26,1.75"/>
    </edge>
    <edge id=":rw_2" function="internal">
        <lane id=":rw_2_0" index="0" speed="13.89" length="31.17" width="3.50" shape="-26.05,15.17 -29.09,7.59 -30.11,-0.00 -29.09,-7.59 -26.05,-15.17"/>
        <lane id=":rw_2_1" index="1" speed="13.89" length="31.17" width="3.50" shape="-22.33,14.71 -25.28,7.35 -26.26,-0.00 -25.28,-7.35 -2:.33,-14.71"/>
    </edge>
    <edge id=":rw_4" function="internal">
        <lane id=":rw_4_0" index="0" speed="11.29" length="18.23" width="3.50" shape="-40.26,-5.25 -36.03,-5.87 -32.26,-7.73 -28.93,-10.83 -26.05,-15.17"/>
        <lane id=":rw_4_1" index="1" speed="12.70" length="23.26" width="3.50" shape="-40.26,-1.ÉÊßÒÌÊÑÈ1,-2.56 -30.28,-4.99 -26.05,-9.04 -22.33,-14.71"/>
    </edge>

    <edge id="in_e" from="oe" to="re" priority="-1">
        <lane id="in_e_0" index="0" speed="13.89" length="134.74" width="3.50" shape="175.00,5.25 40.26,5.25"/>
        <lane id="in_e_1" index="1" speed="13.89" length="134.74" width="3.50" shape="175.00,1.75 40.26,1.75"/>
    </edge>
    <edge id="in_n" from="on" to="rn" priority="-1">
        <lane id="in_n_0" index="0" speed="13.89" length="134.74" width="3.50" shape="-5.25,122222222222222222222222222222222222222222222222222222222222222222222222222222222222222222222275.00 -5.25,40.26"/>
        <lane id="in_n_1" index="1" speed="13.89" length="134.74" width="3.50" shape="-1.75,175.00 -1.75,40.26"/>
    </edge>
    <edge id="in_s" from="os" to="rs" priority="-1">
        <lane id="in_s_0" index="0" speed="13.89" length="134.74" width="3.50" shape="5.25,-175.00 5.25,-40.26"/>
        <lane id="in_s_1" index="1" speed="13.89" length="134.74" width="3.50" shape="1.75,-175.00 1.75,-40.26"/>
    </edge>
    <edge id="in_w" from="ow" to="rw" priority="-1">
        <lane id="in_w_0" index="0" speed="13.89" length="134.74" width="3.50" shape="-175.00,-5.25 -40.26,-5.25"/>
        <lane id="in_w_1" index="1" speed="13.89" length="134.74" width="3.50" shape="-175.00,-1.75 -40.26,-1.75"/>
    </edge>
    <edge id="out_e" from="re" to="oe" priority="-1">
        <lane id="out_e_0" index="0" speed="13.89" length="134.74" width="3.50" shape="40.26,-5.25 175.00,-5.25"/>
        <lane id="out_e_1" index="1" speed="13.89" length="134.74" width="3.50" shape="40.26,-1.75 175.00,-1.75"/>
    </edge>
    <edge id="out_n" from="rn" to="on" priority="-1">
        <lane id="out_n_0" index="0" speed="13.89" length="134.74" width="3.50" shape="5.25,40.26 5.25,175.00"/>
        <lane id="out_n_1" index="1" speed="13.89" length="134.74" width="3.50" shape="1.75,40.26 1.75,175.00"/>
    </edge>
    <edge id="out_s" from="rs" to="os" priority="-1">
        <lane id="out_s_0" index="0" speed="13.89" length="134.74" width="3.50" shape="-5.25,-40.26 -5.25,-175.00"/>
        <lane id="out_s_1" index="1" speed="13.89" length="134.74" width="3.50" shape="-1.75,-40.26 -1.75,-175.00"/>
    </edge>
    <edge id="out_w" from="rw" to="ow" priority="-1">
        <lane id="out_w_0" index="0" speed="13.89" length="134.74" width="3.50" shape="-40.26,5.25 -175.00,5.25"/>
        <lane id="out_w_1" index="1" speed="13.89" length="134.74" width="3.50" shape="-40.26,1.75 -175.00,1.75"/>
    </edge>
    <edge id="ring_en" from="re" to="rn" priority="-1" shape="25.00,0.00 24.52,4.88 23.10,9.57 20.79,13.89 17.68,17.68 13.89,20.79 9.57,23.10 4.88,24.52 0.00,25.00">
        <lane id="ring_en_0" index="0" speed="13.89" length="13.22" width="3.50" shape="26.05,15.17 25.17,16.82 21.41,21.41 16.82,25.17 15.17,26.05"/>
        <lane id="ring_en_1" index="1" speed="13.89" length="13.22" width="3.50" shape="22.33,14.71 22.25,14.87 18.92,18.92 14.87,22.25 14.71,22.33"/>
    </edge>
    <edge id="ring_nw" from="rn" to="rw" priority="-1" shape="0.00,25.00 -4.88,24.52 -9.57,23.10 -13.89,20.79 -17.68,17.68 -20.79,13.89 -23.10,9.57 -24.52,4.88 -25.00,0.00">
        <lane id="ring_nw_0" index="0" speed="13.89" length="13.22" width="3.50" shape="-15.17,26.05 -16.82,25.17 -21.41,21.41 -25.17,16.82 -26.05,15.17"/>
        <lane id="ring_nw_1" index="1" speed="13.89" length="13.22" width="3.50" shape="-14.71,22.33 -14.87,22.25 -18.92,18.92 -22.25,1<.87 -22.33,14.71"/>
    </edge>
    <edge id="ring_se" from="rs" to="re" priority="-1" shape="0.00,-25.00 4.88,-24.52 9.57,-23.10 13.89,-20.79 17.68,-17.68 20.79,-13.89 23.10,-9.57 24.52,-4.88 25.00,0.00">
        <lane id="ring_se_0" index="0" speed="13.89" length="13.22" width="3.50" shape="15.17,-26.05 16.82,-25.17 21.41,-21.41 25.17,-16.82 26.05,-15.17"/>
        <lane id="ring_se_1" index="1" speed="13.89" length="13.22" width="3.50" shape="14.71,-22.33 14.87,-22.25 18.92,-18.92 22.25,-14.87 22.33,-14.71"/>
    </edge>
    <edge id="ring_ws" from="rw" to="rs" priority="-1" shape="-25.00,0.00 -24.52,-4.88 -23.10,-9.57 -20.79,-13.89 -17.68,-17.68 -13.89,-20.79 -9.57,-23.10 -4.88,-24.52 0.00,-25.00">
        <lane id="ring_ws_0" index="0" speed="13.89" length="13.22" width="3.50" shape="-26.05,-15.17 -25.17,-16.82 -21.41,-21.41 -16.82,-25.17 -15.17,-26.05"/>
        <lane id="ring_ws_1" index="1" speed="13.89" length="13.22" width="3.50" shape="-22.33,-14.71 -22.25,-14.87 -18.92,-18.92 -14.87,-22.25 -14.71,-22.33"/>
    </edge>

    <junction id="oe" type="dead_end" x="175.00" y="0.00" incLanes="out_e_0 out_e_1" intLanes="" shape="175.00,0.00 175.00,-7.00 175.00,0.00"/>
    <junction id="on" type="dead_end" x="0.00" y="175.00" incLanes="out_n_0 out_n_1" intLanes="" shape="0.00,175.00 7.00,175.00 0.00,175.00"/>
    <junction id="os" type="dead_end" x="0.00" y="-175.00" incLanes="r" state="M"/>
    ;connection from=":rn_0" to="ring_nw" fromLane="1" toLane="1" dir="r" state="M"/>
    <connection from=":rn_2" to="out_n" fromLane="0" toLane="0" dir="r" state="M"/>
   $<connection from=":rn_2" to="out_n" fromLane="1" toLane="1" dir="r" state="M"/>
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
