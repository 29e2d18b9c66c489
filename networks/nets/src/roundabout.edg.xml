<?xml version="1.0" encoding="UTF-8"?>
<edges>
  <edge id="ring_en" from="re" to="rn" numLanes="2" speed="13.89" width="3.5" shape="25.000,0.000 24.520,4.877 23.097,9.567 20.787,13.889 17.678,17.678 13.889,20.787 9.567,23.097 4.877,24.520 0.000,25.000"/>
  <edge id="in_e" from="oe" to="re" numLanes="2" speed="13.89" width="3.5"/>
  <edge id="out_e" from="re" to="oe" numLanes="2" speed="13.89" width="3.5"/>
  <edge id="ring_nw" from="rn" to="rw" numLanes="2" speed="13.89" width="3.5" shape="0.000,25.000 -4.877,24.520 -9.567,23.097 -13.889,20.787 -17.678,17.678 -20.787,13.889 -23.097,9.567 -24.520,4.877 -25.000,0.000"/>
  <edge id="in_n" from="on" to="rn" numLanes="2" speed="13.89" width="3.5"/>
  <edge id="out_n" from="rn" to="on" numLanes="2" speed="13.89" width="3.5"/>
  <edge id="ring_ws" from="rw" to="rs" numLanes="2" speed="13.89" width="3.5" shape="-25.000,0.000 -24.520,-4.877 -23.097,-9.567 -20.787,-13.889 -17.678,-17.678 -13.889,-20.787 -9.567,-23.097 -4.877,-24.520 -0.000,-25.000"/>
  <edge id="in_w" from="ow" to="rw" numLanes="2" speed="13.89" width="3.5"/>
  <edge id="out_w" from="rw" to="ow" numLanes="2" speed="13.89" width="3.5"/>
  <edge id="ring_se" from="rs" to="re" numLanes="2" speed="13.89" width="3.5" shape="-0.000,-25.000 4.877,-24.520 9.567,-23.097 13.889,-20.787 17.678,-17.678 20.787,-13.889 23.097,-9.567 24.520,-4.877 25.000,-0.000"/>
  <edge id="in_s" from="os" to="rs" numLanes="2" speed="13.89" width="3.5"/>
  <edge id="out_s" from="rs" to="os" numLanes="2" speed="13.89" width="3.5"/>
  <roundabout edges="ring_en ring_nw ring_ws ring_se"/>
</edges>
