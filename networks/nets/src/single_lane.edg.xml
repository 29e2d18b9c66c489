<?xml version="1.0" encoding="UTF-8"?>
<edges>
  <edge id="ab" from="a" to="b" numLanes="1" speed="22.22" width="3.5"/>
</edges>
