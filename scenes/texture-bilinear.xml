<!--
  texture-bilinear.xml: a bilinear albedo texture: the 8 x 8 checker
  magnified onto a 2 x 2 quad (uvs 0..1), so texels blend smoothly. The
  texture's type and repeat are left at their defaults (bilinear, repeat);
  the right half shows the same with type="bilinear" repeat="true" written
  out, so both halves must look identical and join seamlessly at x = 0.
  Radiance equals the linear albedo (irradiance pi).
-->
<scene>
  <camera eye="0 0 3" view="0 0 -1" fov="40" width="128" height="128"/>
  <light type="directional" direction="0 0 -1" power="3.14159265"/>
  <triangleMesh>
    <material>
      <diffuse><albedo><texture filename="assets/checker.png"/></albedo></diffuse>
    </material>
    <polygon>
      <vertex v="-1 -1 0" t="0 0"/> <vertex v="0 -1 0" t="0.5 0"/> <vertex v="0 1 0" t="0.5 1"/> <vertex v="-1 1 0" t="0 1"/>
    </polygon>
  </triangleMesh>
  <triangleMesh>
    <material>
      <diffuse>
        <albedo><texture type="bilinear" filename="assets/checker.png" repeat="true"/></albedo>
      </diffuse>
    </material>
    <polygon>
      <vertex v="0 -1 0" t="0.5 0"/> <vertex v="1 -1 0" t="1 0"/> <vertex v="1 1 0" t="1 1"/> <vertex v="0 1 0" t="0.5 1"/>
    </polygon>
  </triangleMesh>
</scene>
