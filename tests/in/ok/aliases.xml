<!--
  aliases: the three spellings SEMANTICS 1 accepts with a warning each:
  obj= for filename= on triangleMesh, attenutation= for attenuation=, and
  <shadingFrameTransformation> for <shadingFrameTransform>. Expected: three
  warnings (each suggesting the proper name), no error; the same scene as
  with the proper names.
-->
<scene>
  <light type="point" position="0 2 0" power="50" attenutation="0 0 1"/>
  <triangleMesh obj="../../../scenes/assets/torus.obj">
    <transformation><translation offset="0 0 5"/></transformation>
    <material>
      <shadingFrameTransformation type="bumpMap" scale="0.01">
        <texture filename="../../../scenes/assets/height.png"/>
        <diffuse><albedo value="0.5"/></diffuse>
      </shadingFrameTransformation>
    </material>
  </triangleMesh>
</scene>
