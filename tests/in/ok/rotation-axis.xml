<!--
  rotation-axis: the rotation axis defaults to 0 0 1 and is normalised.
  All three nodes rotate their triangle by 90 degrees about +z, so the
  three baked triangles must be equal (up to rounding): the default axis,
  axis="0 0 5" (not unit length) and rotationZ.
-->
<scene>
  <sceneGraphNode>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <sceneGraphNode>
      <transformation><rotation angle="90"/></transformation>
      <triangleMesh><triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle></triangleMesh>
    </sceneGraphNode>
    <sceneGraphNode>
      <transformation><rotation angle="90" axis="0 0 5"/></transformation>
      <triangleMesh><triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle></triangleMesh>
    </sceneGraphNode>
    <sceneGraphNode>
      <transformation><rotationZ angle="90"/></transformation>
      <triangleMesh><triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle></triangleMesh>
    </sceneGraphNode>
  </sceneGraphNode>
</scene>
