<!--
  singular-transform: a singular matrix is an error: scale="1 1 0" flattens
  everything onto a plane (det = 0). Error at the scale (or its
  transformation): singular transformation.
-->
<scene>
  <sceneGraphNode>
    <transformation><scale scale="1 1 0"/></transformation>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
  </sceneGraphNode>
</scene>
