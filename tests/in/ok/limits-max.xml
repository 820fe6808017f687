<!--
  limits-max: the largest accepted values, compile only (do not render:
  16384 x 1 pixels at 65536 samples): width="16384", samplesPerPixel="65536",
  maxDepth="1024", fov="179.9" (fov must be < 180), spot cutoff="180" (the
  range is (0, 180]). Expected: no error, no warning.
-->
<scene>
  <camera width="16384" height="1" fov="179.9"/>
  <renderer type="recursiveRaytracing" maxDepth="1024" samplesPerPixel="65536"/>
  <light type="spot" position="0 0 0" direction="0 0 1" power="1" cutoff="180" sharpness="0"/>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
