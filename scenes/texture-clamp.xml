<!--
  texture-clamp.xml: repeat="false" clamps texture coordinates to the edge.
  The quad's uvs run from -0.5 to 1.5, so the 8 x 8 checker sits in the
  middle half of the quad and its border texels are stretched out to the
  quad's edges (nearest look-up, so the stretched stripes stay crisp).
-->
<scene>
  <camera eye="0 0 3" view="0 0 -1" fov="40" width="128" height="128"/>
  <light type="directional" direction="0 0 -1" power="3.14159265"/>
  <triangleMesh>
    <material>
      <diffuse>
        <albedo><texture type="nearest" filename="assets/checker.png" repeat="false"/></albedo>
      </diffuse>
    </material>
    <polygon>
      <vertex v="-1 -1 0" t="-0.5 -0.5"/> <vertex v="1 -1 0" t="1.5 -0.5"/> <vertex v="1 1 0" t="1.5 1.5"/> <vertex v="-1 1 0" t="-0.5 1.5"/>
    </polygon>
  </triangleMesh>
</scene>
