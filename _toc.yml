format: jb-book
root: book/intro
parts:
  - caption: Lectures
    chapters:
      - file: lectures/01_why_dynamics
      - file: lectures/02_one_dof_systems
      - file: lectures/03_pendulum
      - file: lectures/04_two_link_arm
      - file: lectures/05_constrained_pendulum
      - file: lectures/06_real_robot
      - file: lectures/07_arms_in_space
  - caption: Reference
    chapters:
      - file: book/notation
      - file: book/instructor
      - file: book/references
