<?xml version="1.0" encoding="UTF-8"?>
<!-- Four-arm roundabout: ring radius 25 m, 2 lanes everywhere, 150 m arms. -->
<nodes>
  <node id="re" x="25.000" y="0.000" type="priority"/>
  <node id="oe" x="175.000" y="0.000" type="priority"/>
  <node id="rn" x="0.000" y="25.000" type="priority"/>
  <node id="on" x="0.000" y="175.000" type="priority"/>
  <node id="rw" x="-25.000" y="0.000" type="priority"/>
  <node id="ow" x="-175.000" y="0.000" type="priority"/>
  <node id="rs" x="-0.000" y="-25.000" type="priority"/>
  <node id="os" x="-0.000" y="-175.000" type="priority"/>
</nodes>
