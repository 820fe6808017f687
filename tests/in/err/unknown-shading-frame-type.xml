<!--
  unknown-shading-frame-type: a shadingFrameTransform type is `normalMap` or
  `bumpMap`. Error: unknown type `displacementMap`.
-->
<scene>
  <triangleMesh>
    <material>
      <shadingFrameTransform type="displacementMap">
        <texture filename="../../../scenes/assets/height.png"/>
        <diffuse><albedo value="0.5"/></diffuse>
      </shadingFrameTransform>
    </material>
    <triangle><vertex v="1 -1 3" t="0 0"/><vertex v="-1 -1 3" t="1 0"/><vertex v="0 1 3" t="0.5 1"/></triangle>
  </triangleMesh>
</scene>
