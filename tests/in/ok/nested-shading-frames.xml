<!--
  nested-shading-frames: shading-frame transforms nest; the outer one
  (bumpMap, channel 1 of height.png, scale 0.02) applies after the inner
  one (normalMap, normal-bumps.png), which perturbs a diffuse lobe. A
  phong lobe beside the inner transform is perturbed by the bump map only.
  Expected: no error, no warning.
-->
<scene>
  <triangleMesh>
    <material>
      <shadingFrameTransform type="bumpMap" scale="0.02" channel="1">
        <texture filename="../../../scenes/assets/height.png"/>
        <shadingFrameTransform type="normalMap">
          <texture filename="../../../scenes/assets/normal-bumps.png"/>
          <diffuse><albedo value="0.5"/></diffuse>
        </shadingFrameTransform>
        <phong><albedo value="0.3"/><sharpness value="50"/></phong>
      </shadingFrameTransform>
    </material>
    <triangle><vertex v="1 -1 3" t="0 0"/><vertex v="-1 -1 3" t="1 0"/><vertex v="0 1 3" t="0.5 1"/></triangle>
  </triangleMesh>
</scene>
