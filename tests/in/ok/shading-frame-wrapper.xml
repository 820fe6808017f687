<!-- The format text's wording of shading frames: the texture and the
     material it applies to inside a <normalMap> / <bumpMap> child named like
     the frame's type. Compiles to the same frames as the direct form. -->
<scene>
  <triangleMesh>
    <material>
      <shadingFrameTransform type="normalMap">
        <normalMap>
          <texture filename="../../../scenes/assets/normal-flat.png"/>
          <material><diffuse><albedo value="0.5"/></diffuse></material>
        </normalMap>
      </shadingFrameTransform>
      <shadingFrameTransform type="bumpMap" scale="0.1" channel="1">
        <bumpMap>
          <texture filename="../../../scenes/assets/height.png"/>
          <phong><albedo value="0.2"/><sharpness value="20"/></phong>
        </bumpMap>
      </shadingFrameTransform>
    </material>
    <triangle><vertex v="0 0 0" t="0 0"/><vertex v="1 0 0" t="1 0"/><vertex v="0 1 0" t="0 1"/></triangle>
  </triangleMesh>
</scene>
