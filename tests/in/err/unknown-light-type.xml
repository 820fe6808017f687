<!--
  unknown-light-type: light types are directional, spot, point and area.
  Error: unknown light type `sun`.
-->
<scene>
  <light type="sun" direction="0 -1 0" power="1"/>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
