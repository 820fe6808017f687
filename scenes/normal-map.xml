<!--
  normal-map.xml: shadingFrameTransform type="normalMap". Two quads facing
  the camera, both with the same plastic (diffuse + phong) BSDF, lit by a
  grazing point light from the upper left.
  Left: a tangent-space normal map of a 4 x 4 grid of domes; the BSDF to
  perturb is the transform's other children: <diffuse ref> and <phong ref>
  to the lobes of the scene-level material "plastic".
  Right: a flat normal map (every texel 128 128 255); the BSDF is a <material
  ref> to the scene-level definition. It must look like an unmapped quad.
  Tangent frame: dp/du = +x, dp/dv = +y, n = +z on both quads.
-->
<scene>
  <camera eye="0 0 3.2" view="0 0 -1" fov="40" width="192" height="96"/>
  <light type="point" position="-3 2 1.5" power="300"/>

  <material id="plastic">
    <diffuse id="grey"><albedo value="0.6"/></diffuse>
    <phong id="shine"><albedo value="0.3"/><sharpness value="40"/></phong>
  </material>

  <triangleMesh>
    <material>
      <shadingFrameTransform type="normalMap">
        <texture type="bilinear" filename="assets/normal-bumps.png"/>
        <diffuse ref="grey"/>
        <phong ref="shine"/>
      </shadingFrameTransform>
    </material>
    <polygon>
      <vertex v="-2.1 -1 0" t="0 0"/> <vertex v="-0.1 -1 0" t="1 0"/> <vertex v="-0.1 1 0" t="1 1"/> <vertex v="-2.1 1 0" t="0 1"/>
    </polygon>
  </triangleMesh>

  <triangleMesh>
    <material>
      <shadingFrameTransform type="normalMap">
        <texture type="nearest" filename="assets/normal-flat.png"/>
        <material ref="plastic"/>
      </shadingFrameTransform>
    </material>
    <polygon>
      <vertex v="0.1 -1 0" t="0 0"/> <vertex v="2.1 -1 0" t="1 0"/> <vertex v="2.1 1 0" t="1 1"/> <vertex v="0.1 1 0" t="0 1"/>
    </polygon>
  </triangleMesh>
</scene>
