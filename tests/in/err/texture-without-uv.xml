<!--
  texture-without-uv: a textured face without texture coordinates is an
  error. The albedo is a texture but the triangle's vertices have no `t`.
  Error: textured face without texture coordinates.
-->
<scene>
  <triangleMesh>
    <material><diffuse><albedo><texture filename="../../../scenes/assets/checker.png"/></albedo></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
