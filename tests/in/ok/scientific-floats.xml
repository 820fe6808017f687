<!--
  scientific-floats: decimal and scientific notation are both accepted, with
  e or E, signed or unsigned exponents and negative mantissas.
  fov="6.0e1" is 60, power="1.2e+02" is 120, albedo "5e-1" is 0.5,
  v="1E0 -1.0e0 3e0" is (1,-1,3), v="-1 -1 0.3E1" is (-1,-1,3),
  v="0 1e-0 30e-1" is (0,1,3).
-->
<scene>
  <camera fov="6.0e1"/>
  <light type="point" position="0 2.5E-1 -1.0e-3" power="1.2e+02"/>
  <triangleMesh>
    <material><diffuse><albedo value="5e-1"/></diffuse></material>
    <triangle><vertex v="1E0 -1.0e0 3e0"/><vertex v="-1 -1 0.3E1"/><vertex v="0 1e-0 30e-1"/></triangle>
  </triangleMesh>
</scene>
