<!--
  limits-min: the smallest accepted values: width="1" height="1",
  samplesPerPixel="1", maxDepth="0" (direct light only). Expected: no
  error, no warning; a 1 x 1 image.
-->
<scene>
  <camera width="1" height="1"/>
  <renderer type="recursiveRaytracing" maxDepth="0" samplesPerPixel="1"/>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
