<!--
  negative-power: powers are linear RGB and must be >= 0. Error: negative
  `power` on the point light (-10).
-->
<scene>
  <light type="point" position="0 2 0" power="-10"/>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
