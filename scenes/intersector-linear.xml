<!--
  intersector-linear.xml: intersector type="linear" (brute force, tests
  every triangle). Must render the same image as with the default bvh
  (closest hit, ties broken by triangle order). Two interpenetrating boxes,
  so the closest-hit choice is visible along their intersection, and a
  torus OBJ (960 triangles) for some work.
-->
<scene>
  <camera eye="0 2 6" view="0 -0.3 -1" fov="40" width="128" height="96"/>
  <intersector type="linear"/>
  <light type="point" position="2 4 3" power="400"/>

  <sceneGraphNode>
    <transformation><translation offset="-1.2 0.6 0"/></transformation>
    <triangleMesh>
      <material><diffuse><albedo value="0.8 0.2 0.2"/></diffuse></material>
      <polygon><vertex v="0.5 -0.5 -0.5"/> <vertex v="0.5 0.5 -0.5"/> <vertex v="0.5 0.5 0.5"/> <vertex v="0.5 -0.5 0.5"/></polygon>
      <polygon><vertex v="-0.5 -0.5 -0.5"/> <vertex v="-0.5 -0.5 0.5"/> <vertex v="-0.5 0.5 0.5"/> <vertex v="-0.5 0.5 -0.5"/></polygon>
      <polygon><vertex v="-0.5 0.5 -0.5"/> <vertex v="-0.5 0.5 0.5"/> <vertex v="0.5 0.5 0.5"/> <vertex v="0.5 0.5 -0.5"/></polygon>
      <polygon><vertex v="-0.5 -0.5 -0.5"/> <vertex v="0.5 -0.5 -0.5"/> <vertex v="0.5 -0.5 0.5"/> <vertex v="-0.5 -0.5 0.5"/></polygon>
      <polygon><vertex v="-0.5 -0.5 0.5"/> <vertex v="0.5 -0.5 0.5"/> <vertex v="0.5 0.5 0.5"/> <vertex v="-0.5 0.5 0.5"/></polygon>
      <polygon><vertex v="-0.5 -0.5 -0.5"/> <vertex v="-0.5 0.5 -0.5"/> <vertex v="0.5 0.5 -0.5"/> <vertex v="0.5 -0.5 -0.5"/></polygon>
    </triangleMesh>
    <sceneGraphNode>
      <transformation><translation offset="0.3 0.2 0.2"/><rotationY angle="45"/><rotationX angle="30"/></transformation>
      <triangleMesh>
        <material><diffuse><albedo value="0.2 0.2 0.8"/></diffuse></material>
      <polygon><vertex v="0.5 -0.5 -0.5"/> <vertex v="0.5 0.5 -0.5"/> <vertex v="0.5 0.5 0.5"/> <vertex v="0.5 -0.5 0.5"/></polygon>
      <polygon><vertex v="-0.5 -0.5 -0.5"/> <vertex v="-0.5 -0.5 0.5"/> <vertex v="-0.5 0.5 0.5"/> <vertex v="-0.5 0.5 -0.5"/></polygon>
      <polygon><vertex v="-0.5 0.5 -0.5"/> <vertex v="-0.5 0.5 0.5"/> <vertex v="0.5 0.5 0.5"/> <vertex v="0.5 0.5 -0.5"/></polygon>
      <polygon><vertex v="-0.5 -0.5 -0.5"/> <vertex v="0.5 -0.5 -0.5"/> <vertex v="0.5 -0.5 0.5"/> <vertex v="-0.5 -0.5 0.5"/></polygon>
      <polygon><vertex v="-0.5 -0.5 0.5"/> <vertex v="0.5 -0.5 0.5"/> <vertex v="0.5 0.5 0.5"/> <vertex v="-0.5 0.5 0.5"/></polygon>
      <polygon><vertex v="-0.5 -0.5 -0.5"/> <vertex v="-0.5 0.5 -0.5"/> <vertex v="0.5 0.5 -0.5"/> <vertex v="0.5 -0.5 -0.5"/></polygon>
      </triangleMesh>
    </sceneGraphNode>
  </sceneGraphNode>

  <sceneGraphNode>
    <transformation><translation offset="1.3 0.6 0"/><rotationX angle="70"/><scale scale="0.8"/></transformation>
    <triangleMesh filename="assets/torus.obj">
      <material><diffuse><albedo value="0.8 0.8 0.3"/></diffuse></material>
    </triangleMesh>
  </sceneGraphNode>
</scene>
