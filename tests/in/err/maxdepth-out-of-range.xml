<!--
  maxdepth-out-of-range: maxDepth must be in 0..=1024. Error: maxDepth="1025"
  on the recursiveRaytracing renderer.
-->
<scene>
  <renderer type="recursiveRaytracing" maxDepth="1025" samplesPerPixel="1"/>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
