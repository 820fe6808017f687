<!--
  phong-sharpness-texture.xml: a Phong sharpness (exponent) read from a
  texture. sharpness.png holds four bands along u in its green channel
  (32, 96, 160, 255 of 255); channel="1" selects green and value="200"
  scales it, so the exponent is about 25, 75, 125 and 200 on the four quarters of
  the torus (u runs around its main ring): the highlight narrows from one
  quarter to the next. Diffuse 0.3 red + phong 0.5: albedos sum to <= 1.
  Torus: assets/torus.obj (has per-vertex normals and uvs).
-->
<scene>
  <camera eye="0 2.5 4" view="0 -2.5 -4" fov="40" width="160" height="128"/>
  <light type="point" position="2 4 3" power="400"/>
  <triangleMesh filename="assets/torus.obj">
    <material>
      <diffuse><albedo value="0.3 0.05 0.05"/></diffuse>
      <phong>
        <albedo value="0.5"/>
        <sharpness value="200" channel="1"><texture type="nearest" filename="assets/sharpness.png"/></sharpness>
      </phong>
    </material>
  </triangleMesh>
</scene>
