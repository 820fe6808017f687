<!--
  unused-texture: a <texture> directly under <scene> is only a preload. Here
  checker.png is preloaded as "nearest" but nothing uses it (the albedo
  uses it as "bilinear", a different cache entry: the cache is keyed by
  filename AND type). Expected: one warning about the unused preload.
-->
<scene>
  <texture type="nearest" filename="../../../scenes/assets/checker.png"/>
  <triangleMesh>
    <material><diffuse><albedo><texture type="bilinear" filename="../../../scenes/assets/checker.png"/></albedo></diffuse></material>
    <triangle><vertex v="1 -1 3" t="0 0"/><vertex v="-1 -1 3" t="1 0"/><vertex v="0 1 3" t="0.5 1"/></triangle>
  </triangleMesh>
</scene>
