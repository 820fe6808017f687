<!--
  negative-sharpness: the phong sharpness must be >= 0. Error: `value` of
  `sharpness` is -5.
-->
<scene>
  <triangleMesh>
    <material><phong><albedo value="0.5"/><sharpness value="-5"/></phong></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
