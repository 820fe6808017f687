<!--
  light-area.xml: an area light whose geometry is given by a <sceneGraphNode>
  child with its own transformation: a 1 x 1 quad facing down, scaled to
  2 x 1 and lifted to y = 2.5. World area A = 2, so radiance
  L = power / (pi A) = 60 / (2 pi) = 9.55. The light's <material> is how the
  lamp reflects other light. Soft shadows, pathtracing renderer.
-->
<scene>
  <camera eye="0 2.5 7" view="0 -0.35 -1" fov="40" width="160" height="120"/>
  <renderer type="pathtracing" samplesPerPixel="32"/>

  <light type="area" power="60">
    <material><diffuse><albedo value="0.9"/></diffuse></material>
    <sceneGraphNode>
      <transformation><translation offset="0 2.5 0"/><scale scale="2 1 1"/></transformation>
      <triangleMesh>
        <polygon><vertex v="-0.5 0 -0.5"/> <vertex v="0.5 0 -0.5"/> <vertex v="0.5 0 0.5"/> <vertex v="-0.5 0 0.5"/></polygon>
      </triangleMesh>
    </sceneGraphNode>
  </light>

  <triangleMesh>
    <material><diffuse><albedo value="0.8"/></diffuse></material>
    <polygon><vertex v="-4 0 -3"/> <vertex v="-4 0 3"/> <vertex v="4 0 3"/> <vertex v="4 0 -3"/></polygon>
  </triangleMesh>

  <sceneGraphNode>
    <transformation><translation offset="0 0.5 0"/><rotationY angle="20"/></transformation>
    <triangleMesh>
      <material><diffuse><albedo value="0.8 0.3 0.3"/></diffuse></material>
      <polygon><vertex v="0.5 -0.5 -0.5"/> <vertex v="0.5 0.5 -0.5"/> <vertex v="0.5 0.5 0.5"/> <vertex v="0.5 -0.5 0.5"/></polygon>
      <polygon><vertex v="-0.5 -0.5 -0.5"/> <vertex v="-0.5 -0.5 0.5"/> <vertex v="-0.5 0.5 0.5"/> <vertex v="-0.5 0.5 -0.5"/></polygon>
      <polygon><vertex v="-0.5 0.5 -0.5"/> <vertex v="-0.5 0.5 0.5"/> <vertex v="0.5 0.5 0.5"/> <vertex v="0.5 0.5 -0.5"/></polygon>
      <polygon><vertex v="-0.5 -0.5 -0.5"/> <vertex v="0.5 -0.5 -0.5"/> <vertex v="0.5 -0.5 0.5"/> <vertex v="-0.5 -0.5 0.5"/></polygon>
      <polygon><vertex v="-0.5 -0.5 0.5"/> <vertex v="0.5 -0.5 0.5"/> <vertex v="0.5 0.5 0.5"/> <vertex v="-0.5 0.5 0.5"/></polygon>
      <polygon><vertex v="-0.5 -0.5 -0.5"/> <vertex v="-0.5 0.5 -0.5"/> <vertex v="0.5 0.5 -0.5"/> <vertex v="0.5 -0.5 -0.5"/></polygon>
    </triangleMesh>
  </sceneGraphNode>
</scene>
