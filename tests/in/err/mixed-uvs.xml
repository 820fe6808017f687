<!--
  mixed-uvs: within one face either every vertex has `t` or none has.
  Error: polygon where 3 of 4 vertices have `t`.
-->
<scene>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <polygon><vertex v="1 -1 3" t="0 0"/><vertex v="-1 -1 3" t="1 0"/><vertex v="-1 1 3" t="1 1"/><vertex v="1 1 3"/></polygon>
  </triangleMesh>
</scene>
