<!--
  zero-rotation-axis: the rotation axis is normalised, so a zero axis is an
  error. Error: axis="0 0 0" on `rotation`.
-->
<scene>
  <sceneGraphNode>
    <transformation><rotation angle="30" axis="0 0 0"/></transformation>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
  </sceneGraphNode>
</scene>
