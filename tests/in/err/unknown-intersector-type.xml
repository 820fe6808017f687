<!--
  unknown-intersector-type: intersector types are linear and bvh. Error:
  unknown intersector type `kdtree`.
-->
<scene>
  <intersector type="kdtree"/>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
