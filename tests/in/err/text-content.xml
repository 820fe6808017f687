<!--
  text-content: no element of the format has text content; values belong in
  attributes. Stray non-whitespace text is an error (my reading of "strict";
  silently ignoring it would hide mistakes like this one, where the user
  meant to change the colour). Error: unexpected text `0.8 0.2 0.2` in
  `albedo`.
-->
<scene>
  <triangleMesh>
    <material><diffuse><albedo value="0.5">0.8 0.2 0.2</albedo></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
