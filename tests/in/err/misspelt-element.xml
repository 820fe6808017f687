<!--
  misspelt-element: <triangelMesh> is a misspelling. Error: unknown element
  `triangelMesh`, did you mean `triangleMesh`?
-->
<scene>
  <triangelMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangelMesh>
</scene>
