<!--
  missing-texture: the texture file does not exist. Error: cannot read
  `nope.png`, naming the resolved path.
-->
<scene>
  <triangleMesh>
    <material><diffuse><albedo><texture filename="nope.png"/></albedo></diffuse></material>
    <triangle><vertex v="1 -1 3" t="0 0"/><vertex v="-1 -1 3" t="1 0"/><vertex v="0 1 3" t="0.5 1"/></triangle>
  </triangleMesh>
</scene>
