<?xml version="1.0" encoding="UTF-8"?>
<!-- A 400 m one-lane one-way road (test net: followers cannot change lanes). -->
<nodes>
  <node id="a" x="0.0" y="0.0" type="priority"/>
  <node id="b" x="400.0" y="0.0" type="priority"/>
</nodes>
