<!--
  defaults: a scene with nothing but one triangle. Everything else takes
  its default: camera (eye 0 0 0, view 0 0 1, up 0 1 0, fov 60, 256 x 256,
  auto false), renderer raycasting, intersector bvh, no lights (a black
  image). Expect exactly one warning: geometry without a material binding
  gets diffuse albedo 0.5. The triangle faces the camera (normal 0 0 -1).
-->
<scene>
  <triangleMesh>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
