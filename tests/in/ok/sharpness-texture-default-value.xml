<!--
  sharpness-texture-default-value: a sharpness with a texture and no value:
  the value defaults to 1 and the channel to 0, so the exponent is the
  red channel of sharpness.png in [0, 1] (255 - G: 223, 159, 95, 0 of 255
  over the four bands). Second mesh: channel="2" (blue, all 0): exponent 0,
  still valid (s >= 0).
-->
<scene>
  <triangleMesh>
    <material>
      <phong><albedo value="0.5"/><sharpness><texture filename="../../../scenes/assets/sharpness.png"/></sharpness></phong>
    </material>
    <triangle><vertex v="1 -1 3" t="0 0"/><vertex v="-1 -1 3" t="1 0"/><vertex v="0 1 3" t="0.5 1"/></triangle>
  </triangleMesh>
  <triangleMesh>
    <material>
      <phong><albedo value="0.5"/><sharpness channel="2"><texture filename="../../../scenes/assets/sharpness.png"/></sharpness></phong>
    </material>
    <triangle><vertex v="1 -1 4" t="0 0"/><vertex v="-1 -1 4" t="1 0"/><vertex v="0 1 4" t="0.5 1"/></triangle>
  </triangleMesh>
</scene>
