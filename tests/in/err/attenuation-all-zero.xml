<!--
  attenuation-all-zero: attenuation (a0, a1, a2) must not be all zero (the
  light would be infinitely bright). Error: attenuation="0 0 0" on the point
  light.
-->
<scene>
  <light type="point" position="0 2 0" power="10" attenuation="0 0 0"/>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
