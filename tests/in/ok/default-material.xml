<!--
  default-material: geometry with no material binding gets diffuse albedo
  0.5, with ONE warning for the whole scene, not one per mesh: two meshes
  here have no binding (one of them nested in an unbound node); the third
  is bound and is not affected.
-->
<scene>
  <triangleMesh>
    <triangle><vertex v="-1 -1 3"/><vertex v="-3 -1 3"/><vertex v="-2 1 3"/></triangle>
  </triangleMesh>
  <sceneGraphNode>
    <triangleMesh>
      <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
    </triangleMesh>
  </sceneGraphNode>
  <triangleMesh>
    <material><diffuse><albedo value="0.9 0.1 0.1"/></diffuse></material>
    <triangle><vertex v="3 -1 3"/><vertex v="1 -1 3"/><vertex v="2 1 3"/></triangle>
  </triangleMesh>
</scene>
