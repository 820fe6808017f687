<!-- a <bumpMap> wrapper holds the texture and the material; <sphere> is not an element of the format. -->
<scene>
  <material id="m">
    <shadingFrameTransform type="bumpMap">
      <bumpMap><texture filename="../../../scenes/assets/height.png"/><sphere/><diffuse/></bumpMap>
    </shadingFrameTransform>
  </material>
</scene>
