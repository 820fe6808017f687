<!--
  texture-too-large: texture images are limited to 16384 x 16384;
  limit-16385x1.png is 16385 pixels wide. Error: image too large (a clear
  error, not an allocation failure).
-->
<scene>
  <triangleMesh>
    <material><diffuse><albedo><texture filename="../../../scenes/assets/limit-16385x1.png"/></albedo></diffuse></material>
    <triangle><vertex v="1 -1 3" t="0 0"/><vertex v="-1 -1 3" t="1 0"/><vertex v="0 1 3" t="0.5 1"/></triangle>
  </triangleMesh>
</scene>
