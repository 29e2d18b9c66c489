<?xml version="1.0" encoding="UTF-8"?>
<!-- T-intersection: a 2 + 2 lane main road (west-east, 300 m) with a 2 + 2 lane arm to the south (150 m). -->
<nodes>
  <node id="w" x="-150.0" y="0.0" type="priority"/>
  <node id="c" x="0.0" y="0.0" type="priority"/>
  <node id="e" x="150.0" y="0.0" type="priority"/>
  <node id="s" x="0.0" y="-150.0" type="priority"/>
</nodes>
