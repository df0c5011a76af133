<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="MainTree">
  <BehaviorTree ID="MainTree">
    <ReactiveFallback>
      <ReactiveSequence>
        <ReactiveFallback>
          <cube0_placed/>
          <ReactiveSequence>
            <ReactiveFallback>
              <Inverter>
                <cube0_placed/>
              </Inverter>
            </ReactiveFallback>
            <ReactiveFallback>
              <Inverter>
                <have_block/>
              </Inverter>
              <ReactiveSequence>
                <up/>
                <move_place/>
                <down/>
                <place/>
              </ReactiveSequence>
            </ReactiveFallback>
          </ReactiveSequence>
        </ReactiveFallback>
        <ReactiveFallback>
          <task_done/>
          <ReactiveSequence>
            <ReactiveFallback>
              <cube1_placed/>
              <ReactiveSequence>
                <localise/>
                <up/>
                <tuck/>
                <move_pick1/>
                <down/>
                <pick/>
              </ReactiveSequence>
            </ReactiveFallback>
            <up/>
            <ReactiveFallback>
              <Inverter>
                <task_done/>
              </Inverter>
            </ReactiveFallback>
          </ReactiveSequence>
        </ReactiveFallback>
        <ReactiveSequence>
          <localise/>
          <ReactiveFallback>
            <have_block/>
            <ReactiveSequence>
              <up/>
            </ReactiveSequence>
          </ReactiveFallback>
          <move_pick2/>
        </ReactiveSequence>
      </ReactiveSequence>
      <task_done/>
    </ReactiveFallback>
  </BehaviorTree>
  <TreeNodesModel>
    <Action ID="down"/>
    <Action ID="localise"/>
    <Action ID="move_pick1"/>
    <Action ID="move_pick2"/>
    <Action ID="move_place"/>
    <Action ID="pick"/>
    <Action ID="place"/>
    <Action ID="tuck"/>
    <Action ID="up"/>
    <Condition ID="cube0_placed"/>
    <Condition ID="cube1_placed"/>
    <Condition ID="have_block"/>
    <Condition ID="task_done"/>
  </TreeNodesModel>
</root>
