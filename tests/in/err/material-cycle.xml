<!--
  material-cycle: the material "m1" contains a ref to "m2", which contains a
  ref to "m1": its BSDF sum would be infinite. Error: reference cycle
  `m1 -> m2 -> m1`.
-->
<scene>
  <material id="m1">
    <diffuse><albedo value="0.2"/></diffuse>
    <material ref="m2"/>
  </material>
  <material id="m2">
    <phong><albedo value="0.2"/><sharpness value="10"/></phong>
    <material ref="m1"/>
  </material>
  <triangleMesh>
    <material ref="m1"/>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
