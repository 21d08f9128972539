<!--
  Global physics settings for every world that includes youbot.xml; the one place for them.
  World files include this fragment before youbot.xml. Why these values, and what they cost,
  is measured in README.md ("Physics settings").
-->
<mujoco>
  <!-- 2 ms step; elliptic friction cones with impratio 30 make friction stiff enough that a
       grasped object creeps ~0.1 mm in 10 s without the noslip pass (noslip_iterations > 0
       removes even that but nearly doubles the step cost of a furnished house).
       multiccd: a box standing on a cylinder (a table) gets a single MPR contact point without
       it and walks off the table edge; with it the contact is a proper patch. -->
  <option timestep="0.002" cone="elliptic" impratio="30" noslip_iterations="0"
          solver="Newton" iterations="50" tolerance="1e-8">
    <flag multiccd="enable"/>
  </option>
  <!-- Room for ~300 contacts; MuJoCo sizes its stack from njmax (about 60 MB here). -->
  <size njmax="1200" nconmax="300"/>
</mujoco>
