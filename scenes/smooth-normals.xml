<!--
  smooth-normals.xml: per-vertex normals (vertex n). Two 12-sided prisms,
  identical except that the right one's side quads give every vertex the
  normal of the true cylinder, so they are smooth-shaded, while the left one
  has no n and shows its flat facets. The caps have no n (flat) in both:
  one mesh may mix faces with and without n, one face may not.
  Normals are rounded to 4 decimals, so only nearly unit length.
-->
<scene>
  <camera eye="0 3 6" view="0 -2 -6" fov="40" width="160" height="112"/>
  <light type="point" position="-3 5 4" power="700"/>
  <material id="clay"><diffuse><albedo value="0.7 0.6 0.5"/></diffuse></material>

  <sceneGraphNode>
    <transformation><translation offset="-1.2 0 0"/></transformation>
    <triangleMesh>
      <material ref="clay"/>
      <polygon><vertex v="0.8 2 0"/> <vertex v="0.6928 2 0.4"/> <vertex v="0.6928 0 0.4"/> <vertex v="0.8 0 0"/></polygon>
      <polygon><vertex v="0.6928 2 0.4"/> <vertex v="0.4 2 0.6928"/> <vertex v="0.4 0 0.6928"/> <vertex v="0.6928 0 0.4"/></polygon>
      <polygon><vertex v="0.4 2 0.6928"/> <vertex v="0 2 0.8"/> <vertex v="0 0 0.8"/> <vertex v="0.4 0 0.6928"/></polygon>
      <polygon><vertex v="0 2 0.8"/> <vertex v="-0.4 2 0.6928"/> <vertex v="-0.4 0 0.6928"/> <vertex v="0 0 0.8"/></polygon>
      <polygon><vertex v="-0.4 2 0.6928"/> <vertex v="-0.6928 2 0.4"/> <vertex v="-0.6928 0 0.4"/> <vertex v="-0.4 0 0.6928"/></polygon>
      <polygon><vertex v="-0.6928 2 0.4"/> <vertex v="-0.8 2 0"/> <vertex v="-0.8 0 0"/> <vertex v="-0.6928 0 0.4"/></polygon>
      <polygon><vertex v="-0.8 2 0"/> <vertex v="-0.6928 2 -0.4"/> <vertex v="-0.6928 0 -0.4"/> <vertex v="-0.8 0 0"/></polygon>
      <polygon><vertex v="-0.6928 2 -0.4"/> <vertex v="-0.4 2 -0.6928"/> <vertex v="-0.4 0 -0.6928"/> <vertex v="-0.6928 0 -0.4"/></polygon>
      <polygon><vertex v="-0.4 2 -0.6928"/> <vertex v="-0 2 -0.8"/> <vertex v="-0 0 -0.8"/> <vertex v="-0.4 0 -0.6928"/></polygon>
      <polygon><vertex v="-0 2 -0.8"/> <vertex v="0.4 2 -0.6928"/> <vertex v="0.4 0 -0.6928"/> <vertex v="-0 0 -0.8"/></polygon>
      <polygon><vertex v="0.4 2 -0.6928"/> <vertex v="0.6928 2 -0.4"/> <vertex v="0.6928 0 -0.4"/> <vertex v="0.4 0 -0.6928"/></polygon>
      <polygon><vertex v="0.6928 2 -0.4"/> <vertex v="0.8 2 -0"/> <vertex v="0.8 0 -0"/> <vertex v="0.6928 0 -0.4"/></polygon>
      <polygon><vertex v="0.6928 2 -0.4"/> <vertex v="0.4 2 -0.6928"/> <vertex v="-0 2 -0.8"/> <vertex v="-0.4 2 -0.6928"/> <vertex v="-0.6928 2 -0.4"/> <vertex v="-0.8 2 0"/> <vertex v="-0.6928 2 0.4"/> <vertex v="-0.4 2 0.6928"/> <vertex v="0 2 0.8"/> <vertex v="0.4 2 0.6928"/> <vertex v="0.6928 2 0.4"/> <vertex v="0.8 2 0"/></polygon>
    </triangleMesh>
  </sceneGraphNode>

  <sceneGraphNode>
    <transformation><translation offset="1.2 0 0"/></transformation>
    <triangleMesh>
      <material ref="clay"/>
      <polygon><vertex v="0.8 2 0" n="1 0 0"/> <vertex v="0.6928 2 0.4" n="0.866 0 0.5"/> <vertex v="0.6928 0 0.4" n="0.866 0 0.5"/> <vertex v="0.8 0 0" n="1 0 0"/></polygon>
      <polygon><vertex v="0.6928 2 0.4" n="0.866 0 0.5"/> <vertex v="0.4 2 0.6928" n="0.5 0 0.866"/> <vertex v="0.4 0 0.6928" n="0.5 0 0.866"/> <vertex v="0.6928 0 0.4" n="0.866 0 0.5"/></polygon>
      <polygon><vertex v="0.4 2 0.6928" n="0.5 0 0.866"/> <vertex v="0 2 0.8" n="0 0 1"/> <vertex v="0 0 0.8" n="0 0 1"/> <vertex v="0.4 0 0.6928" n="0.5 0 0.866"/></polygon>
      <polygon><vertex v="0 2 0.8" n="0 0 1"/> <vertex v="-0.4 2 0.6928" n="-0.5 0 0.866"/> <vertex v="-0.4 0 0.6928" n="-0.5 0 0.866"/> <vertex v="0 0 0.8" n="0 0 1"/></polygon>
      <polygon><vertex v="-0.4 2 0.6928" n="-0.5 0 0.866"/> <vertex v="-0.6928 2 0.4" n="-0.866 0 0.5"/> <vertex v="-0.6928 0 0.4" n="-0.866 0 0.5"/> <vertex v="-0.4 0 0.6928" n="-0.5 0 0.866"/></polygon>
      <polygon><vertex v="-0.6928 2 0.4" n="-0.866 0 0.5"/> <vertex v="-0.8 2 0" n="-1 0 0"/> <vertex v="-0.8 0 0" n="-1 0 0"/> <vertex v="-0.6928 0 0.4" n="-0.866 0 0.5"/></polygon>
      <polygon><vertex v="-0.8 2 0" n="-1 0 0"/> <vertex v="-0.6928 2 -0.4" n="-0.866 0 -0.5"/> <vertex v="-0.6928 0 -0.4" n="-0.866 0 -0.5"/> <vertex v="-0.8 0 0" n="-1 0 0"/></polygon>
      <polygon><vertex v="-0.6928 2 -0.4" n="-0.866 0 -0.5"/> <vertex v="-0.4 2 -0.6928" n="-0.5 0 -0.866"/> <vertex v="-0.4 0 -0.6928" n="-0.5 0 -0.866"/> <vertex v="-0.6928 0 -0.4" n="-0.866 0 -0.5"/></polygon>
      <polygon><vertex v="-0.4 2 -0.6928" n="-0.5 0 -0.866"/> <vertex v="-0 2 -0.8" n="-0 0 -1"/> <vertex v="-0 0 -0.8" n="-0 0 -1"/> <vertex v="-0.4 0 -0.6928" n="-0.5 0 -0.866"/></polygon>
      <polygon><vertex v="-0 2 -0.8" n="-0 0 -1"/> <vertex v="0.4 2 -0.6928" n="0.5 0 -0.866"/> <vertex v="0.4 0 -0.6928" n="0.5 0 -0.866"/> <vertex v="-0 0 -0.8" n="-0 0 -1"/></polygon>
      <polygon><vertex v="0.4 2 -0.6928" n="0.5 0 -0.866"/> <vertex v="0.6928 2 -0.4" n="0.866 0 -0.5"/> <vertex v="0.6928 0 -0.4" n="0.866 0 -0.5"/> <vertex v="0.4 0 -0.6928" n="0.5 0 -0.866"/></polygon>
      <polygon><vertex v="0.6928 2 -0.4" n="0.866 0 -0.5"/> <vertex v="0.8 2 -0" n="1 0 -0"/> <vertex v="0.8 0 -0" n="1 0 -0"/> <vertex v="0.6928 0 -0.4" n="0.866 0 -0.5"/></polygon>
      <polygon><vertex v="0.6928 2 -0.4"/> <vertex v="0.4 2 -0.6928"/> <vertex v="-0 2 -0.8"/> <vertex v="-0.4 2 -0.6928"/> <vertex v="-0.6928 2 -0.4"/> <vertex v="-0.8 2 0"/> <vertex v="-0.6928 2 0.4"/> <vertex v="-0.4 2 0.6928"/> <vertex v="0 2 0.8"/> <vertex v="0.4 2 0.6928"/> <vertex v="0.6928 2 0.4"/> <vertex v="0.8 2 0"/></polygon>
    </triangleMesh>
  </sceneGraphNode>
</scene>
