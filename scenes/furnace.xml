<!--
  furnace.xml: a white furnace test. A closed box, faces CCW seen from
  INSIDE (so all its front faces point inwards), is an area light with a
  diffuse albedo 0.5 material; the camera sits inside. The unit cube is
  scaled by 2 in the mesh's own transformation, so the world area is
  A = 6 * 2 * 2 = 24 and power = 24 pi gives emitted radiance
  L = power / (pi A) = 1. Every pixel must converge to
  L / (1 - albedo) = 2 (pathtracing, unbiased; use .exr output to see it,
  a PNG clamps it to white). With directOnly it would be 1 + 0.5 = 1.5.
-->
<scene>
  <camera eye="0 0 0" view="0.3 0.2 1" fov="90" width="64" height="64"/>
  <renderer type="pathtracing" samplesPerPixel="64"/>
  <light type="area" power="75.39822368615503">
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangleMesh>
      <transformation><scale scale="2"/></transformation>
      <polygon><vertex v="0.5 -0.5 0.5"/> <vertex v="0.5 0.5 0.5"/> <vertex v="0.5 0.5 -0.5"/> <vertex v="0.5 -0.5 -0.5"/></polygon>
      <polygon><vertex v="-0.5 0.5 -0.5"/> <vertex v="-0.5 0.5 0.5"/> <vertex v="-0.5 -0.5 0.5"/> <vertex v="-0.5 -0.5 -0.5"/></polygon>
      <polygon><vertex v="0.5 0.5 -0.5"/> <vertex v="0.5 0.5 0.5"/> <vertex v="-0.5 0.5 0.5"/> <vertex v="-0.5 0.5 -0.5"/></polygon>
      <polygon><vertex v="-0.5 -0.5 0.5"/> <vertex v="0.5 -0.5 0.5"/> <vertex v="0.5 -0.5 -0.5"/> <vertex v="-0.5 -0.5 -0.5"/></polygon>
      <polygon><vertex v="-0.5 0.5 0.5"/> <vertex v="0.5 0.5 0.5"/> <vertex v="0.5 -0.5 0.5"/> <vertex v="-0.5 -0.5 0.5"/></polygon>
      <polygon><vertex v="0.5 -0.5 -0.5"/> <vertex v="0.5 0.5 -0.5"/> <vertex v="-0.5 0.5 -0.5"/> <vertex v="-0.5 -0.5 -0.5"/></polygon>
    </triangleMesh>
  </light>
</scene>
