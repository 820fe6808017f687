<!--
  albedo-texture-preference: an <albedo> with both a value and a <texture>
  uses the texture (the format: "preference if given of 'texture' over a
  fixed 'value'"). The magenta value is ignored; it does NOT scale the
  texture (only a sharpness value scales its texture). Expected: the
  triangle's albedo is the checker texture. (A warning that the value is
  ignored would be reasonable but is not required.)
-->
<scene>
  <triangleMesh>
    <material>
      <diffuse><albedo value="1 0 1"><texture filename="../../../scenes/assets/checker.png"/></albedo></diffuse>
    </material>
    <triangle><vertex v="1 -1 3" t="0 0"/><vertex v="-1 -1 3" t="1 0"/><vertex v="0 1 3" t="0.5 1"/></triangle>
  </triangleMesh>
</scene>
