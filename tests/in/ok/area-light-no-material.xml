<!--
  area-light-no-material: an area light's geometry without a <material>
  reflects nothing (it only emits). It is NOT "geometry without a binding":
  expect no default-material warning. The lit triangle has a material.
  Emitter: a 1 x 1 quad at z = 2 facing +z (away from the camera, toward
  the triangle at z = 3); A = 1, so L = 10 / pi.
-->
<scene>
  <light type="area" power="10">
    <triangleMesh>
      <polygon><vertex v="-0.5 -0.5 2"/> <vertex v="0.5 -0.5 2"/> <vertex v="0.5 0.5 2"/> <vertex v="-0.5 0.5 2"/></polygon>
    </triangleMesh>
  </light>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
