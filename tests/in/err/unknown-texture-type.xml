<!--
  unknown-texture-type: a texture type is `nearest` or `bilinear`. Error:
  unknown texture type `trilinear` (did you mean `bilinear`?).
-->
<scene>
  <triangleMesh>
    <material><diffuse><albedo><texture type="trilinear" filename="../../../scenes/assets/checker.png"/></albedo></diffuse></material>
    <triangle><vertex v="1 -1 3" t="0 0"/><vertex v="-1 -1 3" t="1 0"/><vertex v="0 1 3" t="0.5 1"/></triangle>
  </triangleMesh>
</scene>
