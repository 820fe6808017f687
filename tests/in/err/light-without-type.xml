<!--
  light-without-type: `type` is required on <light>. Error: missing required
  attribute `type` on `light`.
-->
<scene>
  <light position="0 2 0" power="10"/>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
