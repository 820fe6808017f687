<!--
  compound-material.xml: a material's BSDF is the sum of its children.
  Four tori (2 x 2), back row left to right, then front row:
  A: diffuse + phong (red plastic).
  B: diffuse + a nested <compound> that holds a sharp phong and another
     nested <compound> with a broad phong (two highlight lobes).
  C: <material ref> to the scene-level definition "base", whose lobes have
     ids of their own (blue plastic).
  D: <phong ref> re-using base's phong lobe, plus a nested <material>
     holding a yellow diffuse lobe.
  Every sum keeps its albedos <= 1 per channel (no energy-gain warning).
-->
<scene>
  <camera eye="0 5 6" view="0 -5 -6" fov="40" width="160" height="128"/>
  <renderer type="pathtracing" samplesPerPixel="16"/>
  <light type="point" position="1 6 3" power="1500"/>

  <material id="base">
    <diffuse id="blue"><albedo value="0.1 0.2 0.6"/></diffuse>
    <phong id="gloss"><albedo value="0.3"/><sharpness value="60"/></phong>
  </material>

  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <polygon><vertex v="-4 0 -4"/> <vertex v="-4 0 4"/> <vertex v="4 0 4"/> <vertex v="4 0 -4"/></polygon>
  </triangleMesh>

  <sceneGraphNode id="A">
    <transformation><translation offset="-1.5 0.35 -1.5"/></transformation>
    <material>
      <diffuse><albedo value="0.6 0.1 0.1"/></diffuse>
      <phong><albedo value="0.3"/><sharpness value="60"/></phong>
    </material>
    <triangleMesh filename="assets/torus.obj"/>
  </sceneGraphNode>

  <sceneGraphNode id="B">
    <transformation><translation offset="1.5 0.35 -1.5"/></transformation>
    <material>
      <diffuse><albedo value="0.2 0.4 0.1"/></diffuse>
      <compound>
        <phong><albedo value="0.2"/><sharpness value="300"/></phong>
        <compound>
          <phong><albedo value="0.2"/><sharpness value="8"/></phong>
        </compound>
      </compound>
    </material>
    <triangleMesh filename="assets/torus.obj"/>
  </sceneGraphNode>

  <sceneGraphNode id="C">
    <transformation><translation offset="-1.5 0.35 1.5"/></transformation>
    <material ref="base"/>
    <triangleMesh filename="assets/torus.obj"/>
  </sceneGraphNode>

  <sceneGraphNode id="D">
    <transformation><translation offset="1.5 0.35 1.5"/></transformation>
    <material>
      <phong ref="gloss"/>
      <material><diffuse><albedo value="0.5 0.4 0.1"/></diffuse></material>
    </material>
    <triangleMesh filename="assets/torus.obj"/>
  </sceneGraphNode>
</scene>
