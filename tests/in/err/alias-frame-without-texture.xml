<!-- the alias <shadingFrameTransformation> (a warning) of a bumpMap frame without its texture (an error). -->
<scene>
  <material id="m">
    <shadingFrameTransformation type="bumpMap" scale="0.5"><diffuse/></shadingFrameTransformation>
  </material>
</scene>
