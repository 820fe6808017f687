<!--
  negative-attenuation: each attenuation coefficient must be >= 0. Error:
  attenuation="1 -0.5 0" on the point light.
-->
<scene>
  <light type="point" position="0 2 0" power="10" attenuation="1 -0.5 0"/>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
