<nodes>
  <node id="W" x="-200" y="0" type="priority"/>
  <node id="C" x="0" y="0" type="traffic_light"/>
  <node id="E" x="200" y="0" type="priority"/>
  <node id="S" x="0" y="-200" type="priority"/>
  <node id="N" x="0" y="200" type="priority"/>
</nodes>
