<!--
  polygon.xml: concave <polygon>s, which must be triangulated by ear clipping
  (a triangle fan from vertex 0 would fill their notches).
  Left: a five-pointed star (10 vertices). Middle: an arrow (7 vertices) in a
  plane tilted 35 degrees about the x axis (not axis-aligned; coordinates
  rounded to 4 decimals, so only nearly planar: best-fit plane). Right: a
  comb with three teeth (12 vertices). All CCW seen from the camera, over a
  black background: nothing may appear between the star's points, beside
  the arrow's shaft or between the comb's teeth.
-->
<scene>
  <camera eye="0 0 5" view="0 0 -1" fov="40" width="192" height="96"/>
  <light type="directional" direction="0 0 -1" power="3.14159265"/>
  <triangleMesh>
    <material><diffuse><albedo value="0.9 0.8 0.2"/></diffuse></material>
      <polygon><vertex v="-2.2 1 0"/> <vertex v="-2.4351 0.3236 0"/> <vertex v="-3.1511 0.309 0"/> <vertex v="-2.5804 -0.1236 0"/> <vertex v="-2.7878 -0.809 0"/> <vertex v="-2.2 -0.4 0"/> <vertex v="-1.6122 -0.809 0"/> <vertex v="-1.8196 -0.1236 0"/> <vertex v="-1.2489 0.309 0"/> <vertex v="-1.9649 0.3236 0"/></polygon>
  </triangleMesh>
  <triangleMesh>
    <material><diffuse><albedo value="0.2 0.7 0.9"/></diffuse></material>
      <polygon><vertex v="-0.8 -0.2048 0.1434"/> <vertex v="0.2 -0.2048 0.1434"/> <vertex v="0.2 -0.4915 0.3441"/> <vertex v="0.9 0 0"/> <vertex v="0.2 0.4915 -0.3441"/> <vertex v="0.2 0.2048 -0.1434"/> <vertex v="-0.8 0.2048 -0.1434"/></polygon>
  </triangleMesh>
  <triangleMesh>
    <material><diffuse><albedo value="0.8 0.3 0.6"/></diffuse></material>
      <polygon><vertex v="1.4 -0.8 0"/> <vertex v="3 -0.8 0"/> <vertex v="3 0.8 0"/> <vertex v="2.7 0.8 0"/> <vertex v="2.7 -0.2 0"/> <vertex v="2.35 -0.2 0"/> <vertex v="2.35 0.8 0"/> <vertex v="2.05 0.8 0"/> <vertex v="2.05 -0.2 0"/> <vertex v="1.7 -0.2 0"/> <vertex v="1.7 0.8 0"/> <vertex v="1.4 0.8 0"/></polygon>
  </triangleMesh>
</scene>
