<!--
  unknown-renderer-type: renderer types are raycasting, recursiveRaytracing
  and pathtracing. Error: unknown renderer type `pathtracer`, did you mean
  `pathtracing`?
-->
<scene>
  <renderer type="pathtracer"/>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
