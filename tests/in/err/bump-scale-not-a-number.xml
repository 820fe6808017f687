<!-- the bumpMap frame's scale is a float; channel is 0..=3. -->
<scene>
  <material id="m">
    <shadingFrameTransform type="bumpMap" scale="high" channel="7">
      <texture filename="../../../scenes/assets/height.png"/>
      <diffuse/>
    </shadingFrameTransform>
  </material>
</scene>
