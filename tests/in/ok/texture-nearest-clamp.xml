<!--
  texture-nearest-clamp: type="nearest" repeat="false": nearest texel, clamped to the edge.
  uv-test.png is 2 x 2: bottom-left red, bottom-right green, top-left blue,
  top-right white; (0,0) is the image's bottom-left, texel centres at 0.25
  and 0.75. The quad's uvs run from -0.5 to 1.5 (u = x + 0.5, v = y + 0.5).
  Expected albedo (linear): at uv (1.25, 0.25): green (clamped to u = 1);
  at (-0.25, 0.25): red; at (0.25, 1.25): blue; at (1.4, 1.4): white.
-->
<scene>
  <camera eye="0 0 3" view="0 0 -1" fov="60" width="64" height="64"/>
  <light type="directional" direction="0 0 -1" power="3.14159265"/>
  <triangleMesh>
    <material>
      <diffuse><albedo><texture type="nearest" repeat="false" filename="../../../scenes/assets/uv-test.png"/></albedo></diffuse>
    </material>
    <polygon>
      <vertex v="-1 -1 0" t="-0.5 -0.5"/> <vertex v="1 -1 0" t="1.5 -0.5"/>
      <vertex v="1 1 0" t="1.5 1.5"/> <vertex v="-1 1 0" t="-0.5 1.5"/>
    </polygon>
  </triangleMesh>
</scene>
