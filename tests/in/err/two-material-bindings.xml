<!--
  two-material-bindings: at most one <material> binding per node. Error at
  the second <material> child of the triangleMesh.
-->
<scene>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <material><diffuse><albedo value="0.8 0 0"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
