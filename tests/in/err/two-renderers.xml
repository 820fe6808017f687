<!--
  two-renderers: at most one <renderer>. Error at the second renderer.
-->
<scene>
  <renderer type="raycasting"/>
  <renderer type="pathtracing"/>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
