<?xml version="1.0" encoding="UTF-8"?>
<!-- A 400 m, 3 + 3 lane two-way straight road (the multi-lane straight test net). -->
<nodes>
  <node id="w" x="0.0" y="0.0" type="priority"/>
  <node id="e" x="400.0" y="0.0" type="priority"/>
</nodes>
