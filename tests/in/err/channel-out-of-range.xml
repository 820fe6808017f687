<!--
  channel-out-of-range: a texture channel is 0..=3 (r, g, b, a). Error:
  channel="4" on `sharpness`.
-->
<scene>
  <triangleMesh>
    <material>
      <phong>
        <albedo value="0.5"/>
        <sharpness value="100" channel="4"><texture filename="../../../scenes/assets/sharpness.png"/></sharpness>
      </phong>
    </material>
    <triangle><vertex v="1 -1 3" t="0 0"/><vertex v="-1 -1 3" t="1 0"/><vertex v="0 1 3" t="0.5 1"/></triangle>
  </triangleMesh>
</scene>
