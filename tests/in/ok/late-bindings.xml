<!--
  late-bindings: a node's <transformation> and <material> children apply to
  all of its geometry wherever they stand among its children (SEMANTICS 3
  says so for transformations; for the material binding this is my reading
  of "binds that material to the node's geometry"). Here both come AFTER the
  triangleMesh. Expected: one triangle at (1,-1,4), (-1,-1,4), (0,1,4),
  diffuse 0.8 0.4 0.1, and no default-material warning.
-->
<scene>
  <sceneGraphNode>
    <triangleMesh>
      <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
    </triangleMesh>
    <transformation><translation offset="0 0 1"/></transformation>
    <material><diffuse><albedo value="0.8 0.4 0.1"/></diffuse></material>
  </sceneGraphNode>
</scene>
