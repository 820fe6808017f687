<!--
  texture-nearest.xml: a nearest-neighbour albedo texture (8 x 8 checker)
  on a 2 x 2 quad facing the camera, with uvs 0..2 and repeat="true", so the
  checker repeats 2 x 2 times with crisp texel edges. The <texture> directly
  under <scene> is a preload; the albedo's texture (same filename and type)
  uses the cached image. Lighting: a directional light with irradiance pi
  straight onto the quad, so the radiance equals the (linear) albedo.
-->
<scene>
  <camera eye="0 0 3" view="0 0 -1" fov="40" width="128" height="128"/>
  <texture type="nearest" filename="assets/checker.png"/>
  <light type="directional" direction="0 0 -1" power="3.14159265"/>
  <triangleMesh>
    <material>
      <diffuse>
        <albedo><texture type="nearest" filename="assets/checker.png" repeat="true"/></albedo>
      </diffuse>
    </material>
    <polygon>
      <vertex v="-1 -1 0" t="0 0"/> <vertex v="1 -1 0" t="2 0"/> <vertex v="1 1 0" t="2 2"/> <vertex v="-1 1 0" t="0 2"/>
    </polygon>
  </triangleMesh>
</scene>
