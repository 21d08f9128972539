<!--
  Global physics settings for every world that includes youbot.xml. One place for them:
  world files include this fragment next to youbot.xml. See README.md for why and what was
  measured.
-->
<mujoco>
  <option timestep="0.002" cone="elliptic" impratio="10" noslip_iterations="5"
          solver="Newton" iterations="50" tolerance="1e-8">
    <flag multiccd="enable"/>
  </option>
  <size njmax="1200" nconmax="300"/>
</mujoco>
