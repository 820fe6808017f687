<!--
  nan: non-finite numbers are errors. Error: `nan` is not a finite number,
  in the `offset` of `scene > sceneGraphNode > transformation > translation`.
-->
<scene>
  <sceneGraphNode>
    <transformation><translation offset="nan 0 0"/></transformation>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
  </sceneGraphNode>
</scene>
