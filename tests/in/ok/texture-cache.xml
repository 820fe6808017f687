<!--
  texture-cache: textures are cached by (filename, type) and each image file
  is read once. checker.png is used three times as "nearest" (a preload
  under <scene>, a diffuse albedo, a phong albedo with repeat written out)
  and once as "bilinear" (type left to its default). Each material has one
  lobe only, so there is no energy-gain warning. Expected: two texture
  entries in the blob (nearest and bilinear checker), no warning (the
  preload is used).
-->
<scene>
  <texture type="nearest" filename="../../../scenes/assets/checker.png"/>
  <triangleMesh>
    <material><diffuse><albedo><texture type="nearest" filename="../../../scenes/assets/checker.png"/></albedo></diffuse></material>
    <triangle><vertex v="1 -1 3" t="0 0"/><vertex v="-1 -1 3" t="1 0"/><vertex v="0 1 3" t="0.5 1"/></triangle>
  </triangleMesh>
  <triangleMesh>
    <material>
      <phong>
        <albedo><texture type="nearest" filename="../../../scenes/assets/checker.png" repeat="true"/></albedo>
        <sharpness value="10"/>
      </phong>
    </material>
    <triangle><vertex v="1 -1 4" t="0 0"/><vertex v="-1 -1 4" t="1 0"/><vertex v="0 1 4" t="0.5 1"/></triangle>
  </triangleMesh>
  <triangleMesh>
    <material><diffuse><albedo><texture filename="../../../scenes/assets/checker.png"/></albedo></diffuse></material>
    <triangle><vertex v="1 -1 5" t="0 0"/><vertex v="-1 -1 5" t="1 0"/><vertex v="0 1 5" t="0.5 1"/></triangle>
  </triangleMesh>
</scene>
