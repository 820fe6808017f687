<!-- a shading frame takes one texture: here one in the frame and one in its <normalMap> wrapper. -->
<scene>
  <material id="m">
    <shadingFrameTransform type="normalMap">
      <texture filename="../../../scenes/assets/normal-flat.png"/>
      <normalMap><texture filename="../../../scenes/assets/normal-bumps.png"/><diffuse/></normalMap>
    </shadingFrameTransform>
  </material>
</scene>
