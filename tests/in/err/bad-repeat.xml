<!-- texture repeat must be `true` or `false`. -->
<scene>
  <texture filename="../../../scenes/assets/checker.png" repeat="yes"/>
</scene>
