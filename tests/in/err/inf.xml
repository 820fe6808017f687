<!--
  inf: non-finite numbers are errors: "inf", and also "1e999", which
  overflows to infinity. Two errors: the `scale` (inf) and the vertex `v`
  (1e999).
-->
<scene>
  <sceneGraphNode>
    <transformation><scale scale="inf"/></transformation>
    <triangleMesh>
      <material><diffuse><albedo value="0.5"/></diffuse></material>
      <triangle><vertex v="1e999 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
    </triangleMesh>
  </sceneGraphNode>
</scene>
