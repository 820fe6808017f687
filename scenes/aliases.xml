<!--
  aliases.xml: the three spellings from the user's format text that
  SEMANTICS 1 accepts, each with a warning (this is the only scene that
  uses them):
  - obj="..." for the filename of a triangleMesh,
  - attenutation="..." for attenuation (on the spot light),
  - <shadingFrameTransformation> for <shadingFrameTransform>.
  Expected: three warnings, and the same image as with the proper names.
-->
<scene>
  <camera eye="0 2.5 5" view="0 -0.5 -1" fov="40" width="160" height="120"/>
  <light type="spot" position="0 4 1" direction="0 -1 -0.2" cutoff="40" sharpness="2" power="800" attenutation="0 0 1"/>

  <triangleMesh>
    <material>
      <shadingFrameTransformation type="normalMap">
        <texture filename="assets/normal-bumps.png"/>
        <diffuse><albedo value="0.7"/></diffuse>
      </shadingFrameTransformation>
    </material>
    <polygon>
      <vertex v="-3 0 -3" t="0 4"/> <vertex v="-3 0 3" t="0 0"/> <vertex v="3 0 3" t="4 0"/> <vertex v="3 0 -3" t="4 4"/>
    </polygon>
  </triangleMesh>

  <triangleMesh obj="assets/torus.obj">
    <transformation><translation offset="0 0.35 0"/></transformation>
    <material><diffuse><albedo value="0.2 0.5 0.7"/></diffuse></material>
  </triangleMesh>
</scene>
