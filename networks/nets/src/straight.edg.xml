<?xml version="1.0" encoding="UTF-8"?>
<edges>
  <edge id="east" from="w" to="e" numLanes="3" speed="22.22" width="3.5"/>
  <edge id="west" from="e" to="w" numLanes="3" speed="22.22" width="3.5"/>
</edges>
