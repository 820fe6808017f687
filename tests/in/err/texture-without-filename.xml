<!--
  texture-without-filename: `filename` is required on <texture>. Error:
  missing required attribute `filename` on `texture`.
-->
<scene>
  <triangleMesh>
    <material><diffuse><albedo><texture type="nearest"/></albedo></diffuse></material>
    <triangle><vertex v="1 -1 3" t="0 0"/><vertex v="-1 -1 3" t="1 0"/><vertex v="0 1 3" t="0.5 1"/></triangle>
  </triangleMesh>
</scene>
