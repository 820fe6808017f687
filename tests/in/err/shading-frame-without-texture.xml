<!--
  shading-frame-without-texture: a normalMap (or bumpMap) transform needs its
  <texture> child. Error: `shadingFrameTransform type="normalMap"` without a
  texture. (My reading of "A <normalMap> node has a <texture> child node".)
-->
<scene>
  <triangleMesh>
    <material>
      <shadingFrameTransform type="normalMap">
        <diffuse><albedo value="0.5"/></diffuse>
      </shadingFrameTransform>
    </material>
    <triangle><vertex v="1 -1 3" t="0 0"/><vertex v="-1 -1 3" t="1 0"/><vertex v="0 1 3" t="0.5 1"/></triangle>
  </triangleMesh>
</scene>
