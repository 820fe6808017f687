<!--
  two-intersectors: at most one <intersector>. Error at the second one
  (even though both say the same).
-->
<scene>
  <intersector type="bvh"/>
  <intersector type="bvh"/>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
